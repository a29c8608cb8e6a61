// Two arms in the common base frame tau_b and the object they carry together (paper section III, Fig. 1).
//
// Default layout (docs/model.md): tau_b on the table top between the arms, x forward, y to the left
// (arm 1 side), z up. Two LWR-4 mounted upright, base frames at (0, +0.35, 0) (arm 1) and (0, -0.35, 0)
// (arm 2), axes of tau_b. The plate (0.30 m x 0.40 m x 0.01 m, 2.0 kg) is held in front at
// (0.55, 0, 0.35) by both flanges at its left/right edges: TCP_1 at (0.55, +0.2, 0.35) with z_tcp1 = -y_b,
// flange 2 at (0.55, -0.2, 0.35) with z_f2 = +y_b; TCP_2 is flange 2 turned half a turn about x, so both TCP
// frames have the same orientation (q_r = identity at the grasp). Half of the plate goes to each arm.
#pragma once

#include <array>

#include "coop/config.hpp"
#include "coop/model/algorithms.hpp"
#include "coop/model/arm_model.hpp"

namespace coop {

struct BimanualModel {
  static constexpr std::size_t kArms = config::kArms;

  std::array<ArmModel, kArms> arm{};     ///< arm[0] = arm 1, arm[1] = arm 2 (paper's indices 1, 2)
  RigidBodyInertia object;               ///< the carried object in its own frame
  std::array<Pose, kArms> object_in_tcp{};  ///< object frame in each TCP frame (the grasps)
  Scalar share_arm1 = Scalar(0.5);       ///< fraction of the object carried by arm 1; arm 2 gets 1 - share
  std::array<Vec7, kArms> q_home{};      ///< a configuration of each arm that holds the object (grasp poses)
};

struct BimanualData {
  std::array<ArmData, config::kArms> arm{};
};

/// The default layout above, finalized, with the plate split half/half.
[[nodiscard]] BimanualModel make_default_bimanual_model() noexcept;

/// Sets the carried object (rigid body in its frame), its grasps and the share of arm 1 in [0, 1];
/// each arm's payload becomes its share of the object expressed in its TCP frame (added to H and h).
/// Invalid input returns an error and leaves the model as it was.
[[nodiscard]] Status set_carried_object(BimanualModel& model, const RigidBodyInertia& object,
                                        const Pose& object_in_tcp1, const Pose& object_in_tcp2,
                                        Scalar share_arm1) noexcept;

/// Changes only the split (share of arm 1 in [0, 1]).
[[nodiscard]] Status set_object_share(BimanualModel& model, Scalar share_arm1) noexcept;

/// compute_arm_tick for both arms: q = [q_1; q_2], q' = [q'_1; q'_2] (14 joints, eq. 18's theta).
[[nodiscard]] Status compute_bimanual_tick(const BimanualModel& model, BimanualData& data, const Vec14& q,
                                           const Vec14& qd, std::array<ArmKinDyn, config::kArms>& out) noexcept;

}  // namespace coop
