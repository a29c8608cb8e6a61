// The controller tests' rig: the controller on the test plant (plant.hpp), one control period per tick(),
// and a person guiding the object's centre.
#pragma once

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cstddef>

#include "coop/controller/controller.hpp"
#include "plant.hpp"

namespace coop::test {

struct ControllerRig {
  Controller controller;
  ModelPlant plant;
  ControllerOutput out;
  std::size_t work = 0;  ///< samples the background unit of the last tick() processed
  Vec3 start = Vec3::Zero();
  /// The applied gains' largest change between two ticks over the rig's life: K_ap (Frobenius) and K_aq (per axis).
  double max_K_ap_step = 0, max_K_aq_step = 0;
  bool has_last_gains = false;
  /// Report the external joint torques of the person's force, J_i^T (F / 2) at the plant's configuration (a
  /// torque-sensing arm like the LWR-4 under FRI; the plant's object is in the arm model, so without its load).
  bool report_tau_external = false;
  Mat3 last_K_ap = Mat3::Zero();
  Vec3 last_K_aq = Vec3::Zero();

  /// One period on the simulation's deterministic schedule: one background unit while learning is pending,
  /// then the tick with each arm's link, then the plant with the force F [N] on the object's centre.
  Status tick(const Vec3& F = Vec3::Zero(), ArmLink arm1 = ArmLink::kCommanding,
              ArmLink arm2 = ArmLink::kCommanding) {
    work = 0;
    if (controller.learning_pending()) {
      (void)controller.background_step(config::kEncodeSamplesPerSlice, work);
      CHECK(work <= config::kEncodeSamplesPerSlice);
    }
    return tick_alone(F, arm1, arm2);
  }
  /// The tick and the plant only: the learning runs elsewhere (another thread) or not at all.
  Status tick_alone(const Vec3& F = Vec3::Zero(), ArmLink arm1 = ArmLink::kCommanding,
                    ArmLink arm2 = ArmLink::kCommanding) {
    ControllerInput in;
    in.q = plant.q;
    in.qd = plant.qd;
    in.arm = {arm1, arm2};
    if (report_tau_external) {
      std::array<ArmKinDyn, 2> arms;
      (void)compute_bimanual_tick(plant.model, plant.data, plant.q, plant.qd, arms);
      in.tau_external.head<7>() = arms[0].J.topRows<3>().transpose() * (0.5 * F);
      in.tau_external.tail<7>() = arms[1].J.topRows<3>().transpose() * (0.5 * F);
      in.has_tau_external = true;
    }
    const Status s = controller.tick(in, out);
    if (has_last_gains) {
      max_K_ap_step = std::max(max_K_ap_step, (out.K_ap - last_K_ap).norm());
      max_K_aq_step = std::max(max_K_aq_step, (out.K_aq - last_K_aq).cwiseAbs().maxCoeff());
    }
    has_last_gains = true;
    last_K_ap = out.K_ap;
    last_K_aq = out.K_aq;
    plant.step(out.tau, F);
    return s;
  }
};

/// A person guiding the object's centre toward `target` (spring-damper, saturated at 60 N).
inline Vec3 guide(const ControllerRig& r, const Vec3& target) {
  Vec3 F = 400.0 * (target - r.plant.x.p_a) - 40.0 * r.plant.v_a;
  if (F.norm() > 60.0) F *= 60.0 / F.norm();
  return F;
}

}  // namespace coop::test
