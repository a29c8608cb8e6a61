#include "coop/adapt/lead_bound.hpp"

#include <cmath>

#include "coop/control/min_jerk.hpp"

namespace coop {

Status validate(const LeadBoundParams& p) noexcept {
  const bool finite = std::isfinite(p.free_lead_m) && std::isfinite(p.stop_lead_m) && std::isfinite(p.min_rate_factor) &&
                      std::isfinite(p.hold_force_start_N) && std::isfinite(p.hold_force_full_N);
  const bool gate = (p.gate == LeadBoundGate::kPersonForce || p.gate == LeadBoundGate::kAlways) &&
                    p.hold_force_start_N >= Scalar(0) && p.hold_force_full_N > p.hold_force_start_N;
  const bool off = p.free_lead_m == Scalar(0);
  const bool bounds = off || (p.free_lead_m > Scalar(0) && p.stop_lead_m > p.free_lead_m);
  const bool good = finite && bounds && gate && p.min_rate_factor > Scalar(0) && p.min_rate_factor <= Scalar(1) &&
                    p.max_search_points >= 1;
  return good ? Status::kOk : Status::kInvalidArgument;
}

Scalar update_lead_bound(LeadBoundState& s, const LeadBoundParams& p, const PhaseSampler& sampler, const Vec3& p_al,
                         const Vec3& p_am, Scalar hold_force_N, Status& status) noexcept {
  status = Status::kOk;
  if (!p_al.allFinite() || !p_am.allFinite()) {
    status = Status::kNonFinite;
    s.rate_factor = Scalar(1);
    return s.rate_factor;
  }
  const std::size_t filled = sampler.filled();
  if (filled == 0) {
    s.lead_m = Scalar(0);
    s.rate_factor = Scalar(1);
    return s.rate_factor;
  }
  if (s.k >= filled) s.k = filled - 1;
  // forward search from the last projection: the nearest of the next max_search_points grid points
  std::size_t best = s.k;
  Scalar best_d2 = (sampler.mean(best).p_l - p_am).squaredNorm();
  const std::size_t end = (filled - s.k > p.max_search_points + 1) ? s.k + p.max_search_points + 1 : filled;
  for (std::size_t k = s.k + 1; k < end; ++k) {
    const Scalar d2 = (sampler.mean(k).p_l - p_am).squaredNorm();
    if (d2 <= best_d2) {
      best_d2 = d2;
      best = k;
    }
  }
  s.k = best;
  s.lead_m = (p_al - sampler.mean(best).p_l).norm();
  Scalar g = Scalar(1);  // off (free_lead_m 0): the lead is measured for the log, the command never waits
  if (p.free_lead_m > Scalar(0) && s.lead_m > p.free_lead_m) {
    g = s.lead_m >= p.stop_lead_m ? Scalar(0)
                                  : Scalar(1) - min_jerk((s.lead_m - p.free_lead_m) / (p.stop_lead_m - p.free_lead_m));
  }
  if (g < p.min_rate_factor) g = p.min_rate_factor;
  // the gate: kAlways acts on the lead alone; kPersonForce as far as the person holds the plate back
  Scalar h = Scalar(1);
  if (p.gate == LeadBoundGate::kPersonForce) {
    if (!std::isfinite(hold_force_N)) {
      h = Scalar(0);
    } else {
      const Scalar u = (hold_force_N - p.hold_force_start_N) / (p.hold_force_full_N - p.hold_force_start_N);
      h = u <= Scalar(0) ? Scalar(0) : (u >= Scalar(1) ? Scalar(1) : min_jerk(u));
    }
  }
  s.gate = h;
  s.rate_factor = Scalar(1) - h * (Scalar(1) - g);
  return s.rate_factor;
}

}  // namespace coop
