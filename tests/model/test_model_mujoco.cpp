// The model against MuJoCo 2.2.2 (mj_fullM, qfrc_bias, site pose and Jacobian, mj_objectAcceleration) for
// the MJCF that tools/mjcf generates from the same ArmModel (no second copy of the numbers). The generated
// model has no armature, damping, friction loss or springs, gravity from the model, so MuJoCo's rigid-body
// quantities are exactly H and h.
#include <CppUTest/TestHarness.h>

#include <mujoco/mujoco.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

#include "coop/hal/sim/mjcf_writer.hpp"
#include "model_test_support.hpp"

using namespace coop;

namespace {

mjModel* load_xml(const std::string& xml) {
  char path[] = "/tmp/coop_mjcf_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return nullptr;
  const ssize_t written = write(fd, xml.data(), xml.size());
  close(fd);
  if (written != ssize_t(xml.size())) return nullptr;
  char err[1000] = "";
  mjModel* m = mj_loadXML(path, nullptr, err, sizeof err);
  unlink(path);
  if (m == nullptr) std::printf("\nmj_loadXML: %s\n", err);
  return m;
}

struct MjArm {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int site = -1;
  explicit MjArm(const std::string& xml) {
    m = load_xml(xml);
    if (m != nullptr) {
      d = mj_makeData(m);
      site = mj_name2id(m, mjOBJ_SITE, "arm1_tcp");
    }
  }
  ~MjArm() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

}  // namespace

TEST_GROUP(ModelVsMujoco){};

TEST(ModelVsMujoco, GeneratedModelHasPlainRigidBodyDynamics) {
  const ArmModel am = test::test_arm_model();
  MjArm mj(mjcf::arm_mjcf(am));
  CHECK(mj.m != nullptr);
  CHECK_EQUAL(7, mj.m->nq);
  CHECK_EQUAL(7, mj.m->nv);
  CHECK_EQUAL(7, mj.m->nu);
  CHECK(mj.site >= 0);
  for (int i = 0; i < 7; ++i) {
    DOUBLES_EQUAL(0, mj.m->dof_armature[i], 0);
    DOUBLES_EQUAL(0, mj.m->dof_damping[i], 0);
    DOUBLES_EQUAL(0, mj.m->dof_frictionloss[i], 0);
    DOUBLES_EQUAL(am.limits[std::size_t(i)].tau_max, mj.m->actuator_ctrlrange[2 * i + 1], 0);
  }
  DOUBLES_EQUAL(-9.81, mj.m->opt.gravity[2], 0);
  double total = 0;
  for (int b = 0; b < mj.m->nbody; ++b) total += mj.m->body_mass[b];
  DOUBLES_EQUAL(17.5 + am.payload.mass, total, 1e-12);
}

TEST(ModelVsMujoco, KinematicsMassMatrixAndBiasEqualMujoco) {
  const ArmModel am = test::test_arm_model();
  mjcf::ArmOptions opt;
  opt.include_visuals = false;
  MjArm mj(mjcf::arm_mjcf(am, opt));
  CHECK(mj.m != nullptr);
  test::Rng rng(51);
  double e_fk = 0, e_J = 0, e_jd = 0, e_H = 0, e_h = 0, e_g = 0;
  for (int n = 0; n < 1000; ++n) {
    const Vec7 q = test::random_q(rng, am), qd = test::random_qd(rng, am);
    ArmData d;
    ArmKinDyn out;
    COOP_CHECK_OK(compute_arm_tick(am, d, q, qd, out));
    for (int i = 0; i < 7; ++i) {
      mj.d->qpos[i] = q[i];
      mj.d->qvel[i] = qd[i];
      mj.d->ctrl[i] = 0;
    }
    mj_forward(mj.m, mj.d);
    // TCP pose and Jacobian
    Vec3 p(mj.d->site_xpos + 3 * mj.site);
    Mat3 R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mj.d->site_xmat + 9 * mj.site);
    e_fk = std::max({e_fk, (p - out.tcp.p).cwiseAbs().maxCoeff(), (R - out.tcp.R).cwiseAbs().maxCoeff()});
    Eigen::Matrix<double, 3, 7, Eigen::RowMajor> jp, jr;
    mj_jacSite(mj.m, mj.d, jp.data(), jr.data(), mj.site);
    Mat67 J;
    J << jp, jr;
    e_J = std::max(e_J, (J - out.J).cwiseAbs().maxCoeff());
    // H and h
    Eigen::Matrix<double, 7, 7, Eigen::RowMajor> H;
    mj_fullM(mj.m, H.data(), mj.d->qM);
    e_H = std::max(e_H, test::relative_error(out.H, H));
    e_h = std::max(e_h, test::relative_error(out.h, Eigen::Map<const Vec7>(mj.d->qfrc_bias)));
    // J'q': TCP acceleration with q'' = 0 (cacc has the world accelerating at -gravity: add it back)
    for (int i = 0; i < 7; ++i) mj.d->qacc[i] = 0;
    mj_rnePostConstraint(mj.m, mj.d);
    double acc[6];
    mj_objectAcceleration(mj.m, mj.d, mjOBJ_SITE, mj.site, acc, 0);
    Vec6 jd;
    jd << acc[3] + am.gravity_b.x(), acc[4] + am.gravity_b.y(), acc[5] + am.gravity_b.z(), acc[0], acc[1], acc[2];
    e_jd = std::max(e_jd, test::relative_error(out.Jdot_qdot, jd));
    // g: q' = 0
    for (int i = 0; i < 7; ++i) mj.d->qvel[i] = 0;
    mj_forward(mj.m, mj.d);
    e_g = std::max(e_g, test::relative_error(out.g, Eigen::Map<const Vec7>(mj.d->qfrc_bias)));
  }
  std::printf("\n  vs MuJoCo: FK %.1e, J %.1e (abs); J'q' %.1e, H %.1e, h %.1e, g %.1e (rel)\n", e_fk, e_J, e_jd,
              e_H, e_h, e_g);
  CHECK(e_fk <= 1e-12);
  CHECK(e_J <= 1e-12);
  CHECK(e_jd <= 1e-8);
  CHECK(e_H <= 1e-8);
  CHECK(e_h <= 1e-8);
  CHECK(e_g <= 1e-8);
}

TEST(ModelVsMujoco, BimanualSceneHoldsThePlateAtHome) {
  const BimanualModel b = make_default_bimanual_model();
  mjModel* m = load_xml(mjcf::bimanual_mjcf(b));
  CHECK(m != nullptr);
  CHECK_EQUAL(14, m->nq);
  CHECK_EQUAL(14, m->nu);
  CHECK_EQUAL(1, m->nkey);
  mjData* d = mj_makeData(m);
  mj_resetDataKeyframe(m, d, 0);
  mj_forward(m, d);
  BimanualData bd;
  std::array<ArmKinDyn, 2> out;
  Vec14 q, qd = Vec14::Zero();
  q << b.q_home[0], b.q_home[1];
  COOP_CHECK_OK(compute_bimanual_tick(b, bd, q, qd, out));
  const char* sites[2] = {"arm1_tcp", "arm2_tcp"};
  for (int a = 0; a < 2; ++a) {
    const int s = mj_name2id(m, mjOBJ_SITE, sites[a]);
    CHECK(s >= 0);
    COOP_CHECK_NEAR_MAT(out[std::size_t(a)].tcp.p, Vec3(d->site_xpos + 3 * s), 1e-12);
    // holding the plate still: MuJoCo's bias force (gravity incl. the plate share) = our g
    CHECK(test::relative_error(out[std::size_t(a)].g, Eigen::Map<const Vec7>(d->qfrc_bias + 7 * a)) <= 1e-10);
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}
