// Beyond the paper (docs/adaptation.md "A command that waits for the person"): a bound on how far the command
// may run ahead of the person along the path. (38) alone slows the command by at most nu_max when the person
// holds back, so the command keeps moving away from them (up to ln(nu_max) / lambda ahead, about 9 cm with the
// defaults) into a part of the path they have not reached.
//
// The plate's place on the path is its projection onto the part of the path this repetition has commanded so
// far (the sampler's grid points p_a,l(x_k), k < filled): the nearest grid point, found by a forward search
// that starts at the last one. Its lead is the distance from there to the command, |p_a,l(x) - p_a,l(x_k)|.
// The phase rate is multiplied by
//   g(lead) = 1                          for lead <= free_lead_m
//           = 1 - smooth((lead - free) / (stop - free))   in between (smooth: the minimum-jerk blend)
//           = 0                          for lead >= stop_lead_m
// floored at min_rate_factor, i.e. the tick integrates the SS-DMPs with nu / max(g, min_rate_factor). The
// value (38) stores for learning stays its own nu: the bound makes the command wait, it does not teach the skill.
//
// A plate that lags because nobody pushes it (the person let go: the robot alone pulls it against the joints'
// friction with k_a,z) looks the same as one a person holds back. The person's force tells them apart, where the
// robot measures it (FRI's estimated external joint torques): with the gate kPersonForce the bound acts only as
// far as the person pulls against the command's direction, h = smooth((F_hold - start) / (full - start)) in
// [0, 1], and the rate factor is 1 - h (1 - g); without a measured force it does not act (h = 0).
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/adapt/phase_samples.hpp"
#include "coop/math/types.hpp"
#include "coop/status.hpp"

namespace coop {

/// When the bound acts (file comment).
enum class LeadBoundGate : std::uint8_t {
  kPersonForce,  ///< only as far as the measured person's force holds the plate back (default)
  kAlways,       ///< on the lead alone: also when the plate lags because nobody pushes it (then it never ends)
};

/// Off by default (free_lead_m = 0, the paper's (38) alone): on the lead alone a repetition whose plate nobody
/// pushes waits and does not end; with the person-force gate it ends, but the simulated person holds back with
/// only 2-5 N, at the gate's edge (docs/adaptation.md "A command that waits for the person"). 1.5 / 3 cm are
/// the values measured there.
struct LeadBoundParams {
  Scalar free_lead_m = 0;              ///< the lead up to which g = 1 [m]; 0: off
  Scalar stop_lead_m = Scalar(0.03);   ///< g = 0 from this lead on [m] (> free_lead_m)
  Scalar min_rate_factor = Scalar(0.01);  ///< floor of g (in (0, 1]): the command never stops exactly
  /// Grid points the projection may move forward per tick: bounded work (the command crosses at most ~5 a tick).
  std::size_t max_search_points = 32;
  LeadBoundGate gate = LeadBoundGate::kPersonForce;
  /// kPersonForce: the person's force against the command's direction [N] at which the bound starts to act, and
  /// from which it acts fully (a guiding person pushes along the path; 2 N is above the force estimate's noise).
  Scalar hold_force_start_N = Scalar(2);
  Scalar hold_force_full_N = Scalar(5);
};

/// kInvalidArgument unless free_lead_m is 0 (off) or 0 < free_lead_m < stop_lead_m, all finite,
/// min_rate_factor in (0, 1], max_search_points >= 1 and 0 <= hold_force_start_N < hold_force_full_N.
[[nodiscard]] Status validate(const LeadBoundParams& params) noexcept;

struct LeadBoundState {
  std::size_t k = 0;        ///< the grid point nearest the plate (the search starts here)
  Scalar lead_m = 0;        ///< the last tick's lead [m]
  Scalar rate_factor = 1;   ///< the last tick's rate factor: g floored, gated
  Scalar gate = 1;          ///< the last tick's h (kAlways: 1; kPersonForce without a force: 0)
};

inline void reset(LeadBoundState& state) noexcept { state = LeadBoundState{}; }

/// One tick: the plate's measured position p_am and the command p_al (both tau_b), and the person's force against
/// the command's direction hold_force_N [N] (NaN: not measured); returns the rate factor (g floored, gated; 1
/// when off or when no grid point is filled yet). The lead is measured also when off (state.lead_m, for the
/// log). Non-finite positions keep the state and return 1 with kNonFinite.
[[nodiscard]] Scalar update_lead_bound(LeadBoundState& state, const LeadBoundParams& params,
                                       const PhaseSampler& sampler, const Vec3& p_al, const Vec3& p_am,
                                       Scalar hold_force_N, Status& status) noexcept;

}  // namespace coop
