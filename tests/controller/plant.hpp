// A test plant: both arms integrated with the core's own dynamics, H q'' = tau - h + tau_ext, semi-implicit
// Euler with substeps, and a "person" pulling the object's centre with a spring-damper toward a target.
#pragma once

#include <Eigen/Cholesky>
#include <array>

#include "coop/model/bimanual_model.hpp"
#include "coop/task_space/bimanual_task_space.hpp"

namespace coop::test {

struct ModelPlant {
  BimanualModel model = make_default_bimanual_model();
  BimanualData data;
  Vec14 q = Vec14::Zero(), qd = Vec14::Zero();
  TaskCoordinates x;  // of the last step
  Vec3 v_a = Vec3::Zero();

  ModelPlant() {
    q << model.q_home[0], model.q_home[1];
    update_task();
  }
  void update_task() {
    std::array<ArmKinDyn, 2> arms;
    (void)compute_bimanual_tick(model, data, q, qd, arms);
    TaskSpaceState ts;
    (void)compute_task_space(arms[0], arms[1], qd, ts);
    x = ts.x;
    v_a = ts.xdot_e.head<3>();
  }
  /// One control period with torque tau and a force F_b [N] on the absolute point (split over both TCPs).
  void step(const Vec14& tau, const Vec3& F_b, double dt = 0.001, int substeps = 2) {
    const double h = dt / substeps;
    for (int k = 0; k < substeps; ++k) {
      std::array<ArmKinDyn, 2> arms;
      (void)compute_bimanual_tick(model, data, q, qd, arms);
      Vec14 tau_ext;
      tau_ext.head<7>() = arms[0].J.topRows<3>().transpose() * (0.5 * F_b);
      tau_ext.tail<7>() = arms[1].J.topRows<3>().transpose() * (0.5 * F_b);
      Vec14 qdd;
      qdd.head<7>() = arms[0].H.llt().solve(tau.head<7>() - arms[0].h + tau_ext.head<7>());
      qdd.tail<7>() = arms[1].H.llt().solve(tau.tail<7>() - arms[1].h + tau_ext.tail<7>());
      qd += h * qdd;
      q += h * qd;
    }
    update_task();
  }
};

}  // namespace coop::test
