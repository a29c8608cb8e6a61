// The controller's per-state steps and the helpers they share: plain functions of the constant model and
// the mutable data (controller_data.hpp). Internal to core/src/controller.
#pragma once

#include <cstddef>

#include "coop/controller/controller.hpp"

namespace coop::controller_step {

// --- shared (holding.cpp) ---
/// The initial gains: the configured ones, with the initial stiffness across the path and k_a,z along it in
/// the identity frame (100 N/m by default).
void initial_gains(const ControllerModel& m, ImpedanceGains& g) noexcept;
/// Hold the measured pose of the last tick with the initial gains.
void hold_here(const ControllerModel& m, ControllerData& d) noexcept;
/// The gains of this tick (ControllerData::applied): the state's gains with K_ap moved toward them by one
/// bounded step (step_stiffness_matrix, max_rate dt) from the last tick's applied K_ap.
const ImpedanceGains& apply_gains(const ControllerModel& m, ControllerData& d) noexcept;
/// The law is not running (Idle, Faulted, the fallback torque): no task stiffness or damping is applied, so
/// the next law tick ramps from zero.
void release_gains(ControllerData& d) noexcept;
/// Enter Faulted with `why` as the last error; pending learning work is dropped.
void fault(ControllerData& d, Status why) noexcept;
/// End a motion or the learning as abort() does: hold here, Ready (a skill exists) or Idle.
void stop_and_hold(const ControllerModel& m, ControllerData& d) noexcept;
/// Integrate both SS-DMPs one tick on the common phase with speed scaling nu (Algorithm 1, line 7).
[[nodiscard]] Status step_dmps(const ControllerModel& m, ControllerData& d, Scalar nu) noexcept;
/// The law's reference from the DMPs' outputs of this tick.
void reference_from_dmps(ControllerData& d) noexcept;

// --- the learning handoff, tick side (learning.cpp; controller_data.hpp describes the protocol) ---
/// Post a job for the background (the inputs it reads must be final before this call).
void post_job(ControllerData& d, LearningData::Job job) noexcept;
/// Cancel the posted job if it is still in flight.
void cancel_job(ControllerData& d) noexcept;
/// The background has not yet finished or dropped the posted job.
[[nodiscard]] bool job_in_flight(const ControllerData& d) noexcept;
/// kBusy while the posted job is in flight; then its result (kOk: `learning.candidate` is complete and valid).
[[nodiscard]] Status job_outcome(const ControllerData& d) noexcept;

// --- the learning units, background side ---
void start_encoding(ControllerData& d) noexcept;                                     // encoding.cpp
[[nodiscard]] Status encode_unit(const ControllerModel& m, ControllerData& d, std::size_t max_samples,
                                 std::size_t& work) noexcept;                        // encoding.cpp
[[nodiscard]] Status start_update(const ControllerModel& m, ControllerData& d) noexcept;  // adaptation.cpp
[[nodiscard]] Status update_unit(const ControllerModel& m, ControllerData& d, std::size_t max_samples,
                                 std::size_t& work) noexcept;                        // adaptation.cpp

// --- per state; each returns false when the law must not run this tick (the fallback torque instead) ---
bool step_demonstration(const ControllerModel& m, ControllerData& d) noexcept;               // demonstration.cpp
bool step_encoding(const ControllerModel& m, ControllerData& d) noexcept;                     // encoding.cpp
bool step_cooperation(const ControllerModel& m, ControllerData& d) noexcept;                  // cooperation.cpp
bool step_adaptation(const ControllerModel& m, ControllerData& d) noexcept;                   // adaptation.cpp
bool step_return(const ControllerModel& m, ControllerData& d) noexcept;                       // return.cpp

// --- shared by Cooperating and Adapting (cooperation.cpp) ---
/// Line 7 and lines 8-9: the DMPs at speed scaling nu, the path frame and the gains from the learned
/// covariance at this phase, and the reference from the DMPs. False (and Faulted) when a DMP or the
/// stiffness fails.
bool step_motion(const ControllerModel& m, ControllerData& d, Scalar nu) noexcept;

}  // namespace coop::controller_step
