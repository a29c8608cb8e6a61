// Returning: a minimum-jerk move of both task subspaces back to the skill's start (coop/control/min_jerk.hpp).
#include "coop/control/min_jerk.hpp"
#include "steps.hpp"

namespace coop::controller_step {

bool step_return(const ControllerModel& m, ControllerData& d) noexcept {
  ReturnData& r = d.ret;
  const Scalar T = m.params.return_duration_s;
  r.time_s += m.params.control.dt;
  const MinJerkProfile profile = min_jerk_profile(r.time_s, T);
  min_jerk_blend(r.from.absolute, r.to.absolute, profile, d.reference.absolute);
  min_jerk_blend(r.from.relative, r.to.relative, profile, d.reference.relative);
  if (r.time_s >= T) {
    d.reference = r.to;
    d.state = ControllerState::kReady;
  }
  return true;
}

}  // namespace coop::controller_step
