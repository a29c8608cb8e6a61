#include "coop/model/bimanual_model.hpp"

#include <cmath>

#include "coop/model/lwr4.hpp"

namespace coop {
namespace {

// Default layout (docs/model.md). tau_b: table top between the arms, x forward, y left, z up.
constexpr Scalar kBaseOffsetY_m = Scalar(0.35);  ///< arm bases at y = +-0.35 m (0.70 m apart)
constexpr Scalar kPlateX_m = Scalar(0.55);       ///< plate centre in front of the robot
constexpr Scalar kPlateZ_m = Scalar(0.35);       ///< plate centre height above the table
constexpr Scalar kPlateMass_kg = Scalar(2.0);
constexpr Scalar kPlateDepth_m = Scalar(0.30);   ///< along x_b
constexpr Scalar kPlateWidth_m = Scalar(0.40);   ///< along y_b, between the flanges
constexpr Scalar kPlateThick_m = Scalar(0.01);   ///< along z_b

bool is_rotation(const Mat3& R) noexcept {
  const Scalar tol = Scalar(1e-9);
  return ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() <= tol) &&
         (std::abs(R.determinant() - Scalar(1)) <= tol);
}

Mat3 rot_x(Scalar angle) noexcept {
  const Scalar c = std::cos(angle), s = std::sin(angle);
  Mat3 R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

/// Each arm's payload: its share of the object, expressed in its TCP frame. Validates both parts before
/// changing either arm, so a failure leaves the model as it was.
Status distribute_object(BimanualModel& model, const RigidBodyInertia& object, const Pose (&object_in_tcp)[2],
                         Scalar share_arm1) noexcept {
  const Scalar shares[2] = {share_arm1, Scalar(1) - share_arm1};
  RigidBodyInertia part[2];
  for (std::size_t a = 0; a < config::kArms; ++a) {
    if (!model.arm[a].finalized) return Status::kWrongState;
    part[a] = scale_inertia(transform_inertia(object_in_tcp[a], object), shares[a]);
    const Status s = validate_inertia(part[a]);
    if (!ok(s)) return s;
  }
  for (std::size_t a = 0; a < config::kArms; ++a) {
    const Status s = set_payload(model.arm[a], part[a]);
    if (!ok(s)) return s;  // not reached: part[a] was validated above
    model.object_in_tcp[a] = object_in_tcp[a];
  }
  model.object = object;
  model.share_arm1 = share_arm1;
  return Status::kOk;
}

}  // namespace

BimanualModel make_default_bimanual_model() noexcept {
  BimanualModel model;
  for (std::size_t a = 0; a < config::kArms; ++a) {
    model.arm[a] = lwr4::make_arm_model();
    model.arm[a].base_b.p = Vec3(0, a == 0 ? kBaseOffsetY_m : -kBaseOffsetY_m, 0);
    // TCP_2 is the flange of arm 2 turned half a turn about its x axis, so that at the grasp both TCP frames
    // have the same orientation: q_r = identity, far from the 180 degrees where q_a of (15) is discontinuous
    // (theta_21 / 2 flips there). TCP_1 is the flange of arm 1.
    if (a == 1) model.arm[a].flange_to_tcp.R = rot_x(Scalar(3.14159265358979323846));
    (void)finalize_arm_model(model.arm[a]);
  }
  model.object.mass = kPlateMass_kg;
  model.object.inertia_com = box_inertia(kPlateMass_kg, Vec3(kPlateDepth_m, kPlateWidth_m, kPlateThick_m));
  // Grasps: flange 1 on the plate's left edge with z_f1 = -y_b (towards the plate centre), x_f1 = x_b, so
  // R_b,tcp1 = Rx(+90 deg); flange 2 on the right edge with z_f2 = +y_b, R_b,f2 = Rx(-90 deg), and with the
  // half turn of TCP_2 R_b,tcp2 = Rx(-90 deg) Rx(180 deg) = Rx(+90 deg) = R_b,tcp1. The plate frame has tau_b
  // axes, so the object is (Rx(-90 deg), (0, 0, +w/2)) in TCP_1 and (Rx(-90 deg), (0, 0, -w/2)) in TCP_2.
  const Scalar half_width = kPlateWidth_m / Scalar(2);
  const Scalar kHalfPi = Scalar(1.57079632679489661923);
  model.object_in_tcp[0].R = rot_x(-kHalfPi);
  model.object_in_tcp[0].p = Vec3(0, 0, half_width);
  model.object_in_tcp[1].R = rot_x(-kHalfPi);
  model.object_in_tcp[1].p = Vec3(0, 0, -half_width);
  const Pose grasps[2] = {model.object_in_tcp[0], model.object_in_tcp[1]};
  (void)distribute_object(model, model.object, grasps, Scalar(0.5));
  // Configurations that put TCP_i at the grasp poses (kPlateX_m, +-half_width, kPlateZ_m): damped least squares
  // from 400 random seeds, keeping the solution with the largest joint-limit margin (29.5 deg) and smallest
  // singular value of J (0.23). Arm 2 is the mirror image of arm 1 about the x-z plane of tau_b (joints 1, 3,
  // 5, 7 change sign). tests/model checks FK(q_home) against the grasp poses and the margins.
  model.q_home[0] << -0.10207871328509345, -0.72287618721043267, -0.039959391467291508, 1.579949499475827,
      1.5018082997578961, 1.4550636550483853, 0.73737909414490721;
  const Vec7 mirror = (Vec7() << -1, 1, -1, 1, -1, 1, -1).finished();
  model.q_home[1] = model.q_home[0].cwiseProduct(mirror);
  static_assert(kPlateX_m > 0 && kPlateZ_m > 0, "plate in front of the robot, above the table");
  return model;
}

Status set_carried_object(BimanualModel& model, const RigidBodyInertia& object, const Pose& object_in_tcp1,
                          const Pose& object_in_tcp2, Scalar share_arm1) noexcept {
  if (!std::isfinite(share_arm1) || !object_in_tcp1.R.allFinite() || !object_in_tcp1.p.allFinite() ||
      !object_in_tcp2.R.allFinite() || !object_in_tcp2.p.allFinite())
    return Status::kNonFinite;
  if (share_arm1 < Scalar(0) || share_arm1 > Scalar(1)) return Status::kInvalidArgument;
  if (!is_rotation(object_in_tcp1.R) || !is_rotation(object_in_tcp2.R)) return Status::kInvalidArgument;
  const Status s = validate_inertia(object);
  if (!ok(s)) return s;
  const Pose grasps[2] = {object_in_tcp1, object_in_tcp2};
  return distribute_object(model, object, grasps, share_arm1);
}

Status set_object_share(BimanualModel& model, Scalar share_arm1) noexcept {
  return set_carried_object(model, model.object, model.object_in_tcp[0], model.object_in_tcp[1], share_arm1);
}

Status compute_bimanual_tick(const BimanualModel& model, BimanualData& data, const Vec14& q, const Vec14& qd,
                             std::array<ArmKinDyn, config::kArms>& out) noexcept {
  if (!q.allFinite() || !qd.allFinite()) return Status::kNonFinite;
  for (std::size_t a = 0; a < config::kArms; ++a) {
    const Eigen::Index o = Eigen::Index(a * config::kJointsPerArm);
    const Status s = compute_arm_tick(model.arm[a], data.arm[a], q.segment<config::kJointsPerArm>(o), qd.segment<config::kJointsPerArm>(o), out[a]);
    if (!ok(s)) return s;
  }
  return Status::kOk;
}

}  // namespace coop
