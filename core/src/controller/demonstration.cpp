// Demonstrating: the person guides the object; both poses are recorded (Algorithm 1, line 1).
#include "steps.hpp"

namespace coop::controller_step {

bool step_demonstration(const ControllerModel& m, ControllerData& d) noexcept {
  const ControllerParams& p = m.params;
  const TaskCoordinates& x = d.measured.task;
  // The absolute position is free (zero stiffness, light damping); the relative task keeps the grip. The
  // absolute orientation keeps its holding gains toward the orientation the demonstration started with: with
  // K_aq = 0 it is neutrally stable, and a force on the object (which couples into rotation through M_e)
  // turns it without bound (a simulated person pushing the plate tilted it 30-60 deg in 12 s).
  const Quat q_hold = d.reference.absolute.q;  // set by hold_here() in start_demonstration()
  d.reference.absolute = TaskReference{};
  d.reference.absolute.p = x.p_a;
  d.reference.absolute.q = q_hold;
  d.gains.K_ap.setZero();
  d.gains.D_ap = Mat3::Identity() * p.demo_absolute_damping;
  d.gains.D_ap_given = true;
  d.gains.K_aq = p.gains.K_aq;
  d.gains.D_aq = p.gains.D_aq;
  DemonstrationData& demo = d.demonstration;
  if (demo.tick % config::kDemoDecimation == 0) {
    const Status a = demo.absolute.push(demo.time_s, x.p_a, x.q_a);
    const Status r = demo.relative.push(demo.time_s, x.p_r, x.q_r);
    if (!ok(a)) d.last_error = a;
    else if (!ok(r)) d.last_error = r;
  }
  ++demo.tick;
  demo.time_s += p.control.dt;
  return true;
}

}  // namespace coop::controller_step
