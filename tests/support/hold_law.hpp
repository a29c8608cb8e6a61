// A simple law for transport tests and tools: full gravity of the model (with the plate's share) plus a
// joint PD to q_ref (300 Nm/rad, 30 Nm s/rad). Deterministic; no controller involved.
#pragma once

#include <array>

#include "coop/hal/robot_port.hpp"
#include "coop/model/bimanual_model.hpp"

namespace coop::test {

struct HoldLaw {
  BimanualModel model = make_default_bimanual_model();
  BimanualData data;
  Vec14 q_ref = home_q();
  double stiffness_Nm_per_rad = 300.0;
  double damping_Nms_per_rad = 30.0;

  Vec14 home_q() const {
    Vec14 q;
    q << model.q_home[0], model.q_home[1];
    return q;
  }
  Vec14 tau(const hal::RobotState& s) {
    Vec14 q, qd;
    q << s.arm[0].q, s.arm[1].q;
    qd << s.arm[0].qd, s.arm[1].qd;
    std::array<ArmKinDyn, 2> arms;
    (void)compute_bimanual_tick(model, data, q, qd, arms);
    Vec14 g;
    g << arms[0].g, arms[1].g;
    return g + stiffness_Nm_per_rad * (q_ref - q) - damping_Nms_per_rad * qd;
  }
};

}  // namespace coop::test
