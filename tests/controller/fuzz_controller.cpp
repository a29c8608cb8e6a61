// libFuzzer target of coop::Controller. Each input (fuzz_controller_ops.hpp) starts from a fresh init() with a
// parameter variant or from a checkpoint (Ready with the valid skill, a guided demonstration, a repetition
// near its end), then runs a sequence of operations: ticks with the test plant's measurement (plant.hpp, the
// core's own dynamics), perturbed per joint (NaN, Inf, 1e30, 1e300, jumps, frozen, sign, subnormal) and
// with each arm's link chosen; runs of control periods on the plant, with a person guiding the object and
// the background's units before each tick as in simulation; background_step with any max_samples; every
// API call in every state; reset_to_skill with the valid skill, with skills loaded from input bytes or from
// the valid blob with bytes flipped (the CRC fixed or not), and with the valid skill's fields changed
// (bypassing the blob and its CRC). The valid skill (a 0.4 s demonstration on the plant with one learned
// repetition) and the checkpoints are made once, by checked runs, in LLVMFuzzerInitialize.
// clang++ -fsanitize=fuzzer,address,undefined; tools/fuzz-controller builds and runs it.
//
// After every operation a checker aborts with a message when the controller breaks its documented
// contract (controller.hpp, docs/controller.md, docs/control.md):
//  - every tick writes a finite torque within +-tau_max (params().control.tau_max) and within
//    tau_rate_max dt of the previous tick's, except on the first tick after init() (no command before it:
//    "the first tick after reset_control_data is free"); clear_fault() keeps the last command, so the first
//    tick after it is held to the limit too;
//  - ticks change the state only along the documented transitions: a stopped arm or a non-finite
//    measurement faults from every state, Faulted stays Faulted, an arm not applying the torque ends a
//    motion (Ready or Idle), Encoding ends in Ready (or Idle without a skill), Cooperating goes on to
//    Adapting, Adapting, Returning end in Ready;
//  - an API call that returns kOk leads from a state that allows it to exactly the documented next state;
//    the start_* calls succeed only when the last tick had both arms applying the torque and some tick
//    since init() had a usable measurement, clear_fault only when the last tick had no arm stopped; a
//    refused call changes nothing (state, has_skill, last_error, the skill's blob); a call the state
//    forbids answers kWrongState;
//  - the active skill changes only at Encoding -> Ready (repetitions 0), at Adapting -> Ready (repetitions
//    + 1), each possibly followed by a fault of the law in the same tick, and by reset_to_skill (exactly the
//    given skill); has_skill never goes back to false; the active skill always serialises, and its blob
//    loads back to the same bytes;
//  - reset_to_skill accepts exactly the skills validate_dmp's documented rule allows (every value finite,
//    tau and the gains positive, unit quaternions within 1e-9, 1 + min v > 0, bases matching alpha_x,
//    finite covariance weights) when Idle or Ready and no learning job is in flight;
//  - load_skill leaves its output untouched on failure, and what it loads saves to the same bytes;
//  - background_step never changes the state or the skill, does at most max_samples units of work, and
//    kOk (for max_samples > 0) means no job is left in flight.
// COOP_FUZZ_TRACE=1 in the environment prints each operation and state change (to read an input).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "coop/adapt/crc32.hpp"
#include "coop/adapt/skill_store.hpp"
#include "coop/controller/controller.hpp"
#include "fuzz_controller_ops.hpp"
#include "plant.hpp"

using namespace coop;
using namespace coop::fuzz;

namespace {

constexpr std::size_t kBlobSize = skill_blob_size();
/// Control periods per input at most: room for the end of a repetition and its learning from the
/// Cooperating checkpoint, the end of a demonstration and its encoding from the Demonstrating one, and an
/// input below about 9 ms (one period, tick, plant and checks, takes about 0.13 ms under the sanitizers).
constexpr int kMaxPeriods = 64;
constexpr std::uint32_t kUntouched = 0xFFFFFFFFu;  // ControllerOutput::repetition before a tick
/// Joint speed beyond which the plant counts as diverged and is put back at the home pose [rad/s].
constexpr double kPlantMaxSpeed = 50.0;

// --- static storage: the controller (about 440 KB), the plant and the valid skill -----------------------
Controller controller;
test::ModelPlant home_plant;
test::ModelPlant plant;
Skill valid_skill;
std::uint8_t valid_blob[kBlobSize];
Skill scratch_skill, scratch_copy;
std::uint8_t scratch_blob[kBlobSize], scratch_blob2[kBlobSize];
bool trace = false;

struct Reader {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t at = 0;
  std::uint8_t u8() { return at < size ? data[at++] : 0; }
  std::uint16_t u16() {
    const std::uint16_t lo = u8();
    return std::uint16_t(lo | (std::uint16_t(u8()) << 8));
  }
  bool done() const { return at >= size; }
};

/// What the checker compares before and after an operation.
struct Snapshot {
  ControllerState state = ControllerState::kIdle;
  bool has_skill = false;
  Status last_error = Status::kOk;
  bool pending = false;
  std::uint32_t repetitions = 0;
  Skill skill;                // a copy of the active skill
  std::size_t blob_size = 0;  // of `skill` when has_skill, else 0
  std::uint8_t blob[kBlobSize];
};

struct Checker {
  Vec14 tau_prev = Vec14::Zero();
  bool rate_free = true;        ///< the next tick may step freely (the first after init or a checkpoint)
  bool links_applying = false;  ///< the last tick had both arms applying the torque (commanding or stale)
  bool links_stopped = false;   ///< the last tick had an arm stopped
  bool ticked = false;
  bool measured = false;        ///< a tick since init used its measurement
  std::size_t op = 0;           ///< operation index (for messages)
};

Checker check;
Snapshot before, after;

const char* name(ControllerState s) { return to_string(s); }

[[noreturn]] void fail(const char* what, const Snapshot& b, const Snapshot& a) {
  std::fprintf(stderr, "fuzz_controller: INVARIANT BROKEN at operation %zu: %s (state %s -> %s, has_skill %d -> %d, "
               "last_error %s -> %s, repetitions %u -> %u)\n",
               check.op, what, name(b.state), name(a.state), int(b.has_skill), int(a.has_skill),
               to_string(b.last_error), to_string(a.last_error), unsigned(b.repetitions), unsigned(a.repetitions));
  std::abort();
}

[[noreturn]] void fail_here(const char* what) { fail(what, before, after); }

template <typename S, typename F>
void for_each_span(S& skill, F f) {
  for (auto* d : {&skill.absolute, &skill.relative}) {
    f(&d->gains.alpha_z, 1);
    f(&d->gains.beta_z, 1);
    f(&d->gains.alpha_x, 1);
    f(&d->tau, 1);
    f(d->p0.data(), 3);
    f(d->g_p.data(), 3);
    f(d->q0.coeffs().data(), 4);
    f(d->g_o.coeffs().data(), 4);
    f(d->w_p.data(), int(d->w_p.size()));
    f(d->w_o.data(), int(d->w_o.size()));
    f(d->v.data(), int(d->v.size()));
    f(d->shape_basis.centres.data(), int(d->shape_basis.centres.size()));
    f(d->shape_basis.widths.data(), int(d->shape_basis.widths.size()));
    f(d->speed_basis.centres.data(), int(d->speed_basis.centres.size()));
    f(d->speed_basis.widths.data(), int(d->speed_basis.widths.size()));
  }
  f(skill.position_covariance.weights.data(), int(skill.position_covariance.weights.size()));
  f(skill.orientation_covariance.weights.data(), int(skill.orientation_covariance.weights.size()));
}

/// Bit for bit the same skill (every double and the repetitions).
bool same_bits(const Skill& a, const Skill& b) {
  const double* pa[64];
  int counts[64];
  int n = 0;
  for_each_span(a, [&](const double* p, int c) {
    pa[n] = p;
    counts[n++] = c;
  });
  int k = 0;
  bool same = a.repetitions == b.repetitions;
  for_each_span(b, [&](const double* p, int c) {
    same = same && c == counts[k] && std::memcmp(p, pa[k], sizeof(double) * std::size_t(c)) == 0;
    ++k;
  });
  return same;
}

void check_round_trip(const Snapshot& s);

/// The controller as it is now into `s`; the blob is made (and checked) only when the skill's bits differ
/// from what `s` held, or on `full`.
void take(Snapshot& s, bool full = false) {
  s.state = controller.state();
  s.last_error = controller.last_error();
  s.pending = controller.learning_pending();
  s.repetitions = controller.skill().repetitions;
  const bool had_skill = s.has_skill && !full;
  s.has_skill = controller.has_skill();
  if (!s.has_skill) {
    s.blob_size = 0;
    return;
  }
  if (had_skill && same_bits(s.skill, controller.skill())) return;
  s.skill = controller.skill();
  std::size_t n = 0;
  if (!ok(save_skill(s.skill, s.blob, sizeof s.blob, n)) || n != kBlobSize) {
    fail("the active skill does not serialise", s, s);
  }
  s.blob_size = n;
  check_round_trip(s);
}

bool same_skill(const Snapshot& a, const Snapshot& b) {
  return a.blob_size == b.blob_size && std::memcmp(a.blob, b.blob, a.blob_size) == 0;
}

/// The active skill's blob loads back and saves to the same bytes.
void check_round_trip(const Snapshot& s) {
  if (!ok(load_skill(s.blob, s.blob_size, scratch_copy))) fail("the active skill's blob does not load", s, s);
  std::size_t n = 0;
  if (!ok(save_skill(scratch_copy, scratch_blob2, sizeof scratch_blob2, n)) || n != s.blob_size ||
      std::memcmp(scratch_blob2, s.blob, n) != 0) {
    fail("the active skill's blob does not load back to the same bytes", s, s);
  }
}

// --- the documented validity of a skill (validate_dmp's rule, cartesian_dmp.hpp) -----------------------

template <std::size_t K>
bool same_basis(const RbfBasis<K>& b, double alpha_x) {
  const RbfBasis<K> ref = RbfBasis<K>::make(alpha_x);
  return b.centres == ref.centres && b.widths == ref.widths;
}

bool documented_valid(const CartesianDmp& d) {
  const bool finite = d.w_p.allFinite() && d.w_o.allFinite() && d.v.allFinite() && d.p0.allFinite() &&
                      d.g_p.allFinite() && d.q0.coeffs().allFinite() && d.g_o.coeffs().allFinite() &&
                      std::isfinite(d.tau) && std::isfinite(d.gains.alpha_z) && std::isfinite(d.gains.beta_z) &&
                      std::isfinite(d.gains.alpha_x);
  if (!finite) return false;
  if (!(d.tau > 0) || !(d.gains.alpha_z > 0) || !(d.gains.beta_z > 0) || !(d.gains.alpha_x > 0)) return false;
  if (std::abs(d.q0.norm() - 1.0) > 1e-9 || std::abs(d.g_o.norm() - 1.0) > 1e-9) return false;
  if (!(1.0 + d.v.minCoeff() > 0)) return false;
  return same_basis(d.shape_basis, d.gains.alpha_x) && same_basis(d.speed_basis, d.gains.alpha_x);
}

bool documented_valid(const Skill& s) {
  return documented_valid(s.absolute) && documented_valid(s.relative) &&
         s.position_covariance.weights.allFinite() && s.orientation_covariance.weights.allFinite();
}

/// Every double of a skill, in a fixed order (for kOpResetMutated); returns how many.
std::size_t skill_fields(Skill& s, double** out) {
  std::size_t n = 0;
  for_each_span(s, [&](double* p, int count) {
    for (int i = 0; i < count; ++i) out[n++] = p + i;
  });
  return n;
}
constexpr std::size_t kMaxSkillFields = 1024;

double value_of(Value kind, double x) {
  switch (kind) {
    case kValueNaN: return std::numeric_limits<double>::quiet_NaN();
    case kValuePlusInf: return std::numeric_limits<double>::infinity();
    case kValueMinusInf: return -std::numeric_limits<double>::infinity();
    case kValueHuge: return 1e30;
    case kValueMinusHuge: return -1e30;
    case kValueZero: return 0.0;
    case kValueMinusOne: return -1.0;
    case kValueNegated: return -x;
    case kValueTiny: return 1e-300;
    case kValueUlp: return std::nextafter(x, std::numeric_limits<double>::infinity());
    case kValuePlusTenth: return x + 0.1;
    case kValueDouble: return 2.0 * x;
    case kValueCount: break;
  }
  return x;
}

std::uint32_t repetitions_of(Value kind, std::uint32_t r) {
  switch (kind) {
    case kValueZero: return 0;
    case kValueMinusOne: return 0xFFFFFFFFu;
    case kValueHuge: return 0x7FFFFFFFu;
    case kValueUlp: return r + 1;
    default: return r;
  }
}

// --- ticks ------------------------------------------------------------------------------------------------

ControllerInput last_input;

bool applying(ArmLink l) { return l == ArmLink::kCommanding || l == ArmLink::kStale; }

bool in_motion(ControllerState s) {
  return s == ControllerState::kDemonstrating || s == ControllerState::kCooperating ||
         s == ControllerState::kAdapting || s == ControllerState::kReturning;
}

/// The documented next states of a tick from `b` to `a`, given what the tick's input reported.
/// `measured`: the tick used the measurement (it filled the whole output); a measurement the model cannot
/// use (non-finite, or finite values whose model is not) faults before the links are looked at.
void check_tick_transition(const Snapshot& b, const Snapshot& a, bool stopped, bool non_finite, bool measured,
                           bool not_applying) {
  using S = ControllerState;
  if (non_finite && measured) fail_here("a non-finite measurement was used");
  if (stopped || !measured) {
    if (a.state != S::kFaulted) fail_here("a stopped arm or an unusable measurement did not fault");
    if (b.state != S::kFaulted) {
      if (non_finite && a.last_error != Status::kNonFinite) fail_here("a non-finite measurement faulted without kNonFinite");
      if (measured && a.last_error != Status::kArmStopped) fail_here("a stopped arm faulted without kArmStopped");
    } else if (a.last_error != b.last_error) {
      fail_here("a tick in Faulted changed last_error");
    }
    return;
  }
  if (a.state == S::kFaulted) {
    if (b.state == S::kFaulted && a.last_error != b.last_error) fail_here("a tick in Faulted changed last_error");
    return;  // every state may fault (model or law failure)
  }
  const S hold = a.has_skill ? S::kReady : S::kIdle;
  if (not_applying && in_motion(b.state)) {
    if (a.state != hold) fail_here("an arm not applying the torque did not end the motion in Ready | Idle");
    if (a.last_error != Status::kArmNotCommanding) fail_here("a motion ended by an arm's link without kArmNotCommanding");
    return;
  }
  bool allowed = false;
  switch (b.state) {
    case S::kIdle: allowed = a.state == S::kIdle; break;
    case S::kReady: allowed = a.state == S::kReady; break;
    case S::kDemonstrating: allowed = a.state == S::kDemonstrating; break;
    case S::kEncoding: allowed = a.state == S::kEncoding || a.state == hold; break;
    case S::kCooperating: allowed = a.state == S::kCooperating || a.state == S::kAdapting; break;
    case S::kAdapting: allowed = a.state == S::kAdapting || a.state == S::kReady; break;
    case S::kReturning: allowed = a.state == S::kReturning || a.state == S::kReady; break;
    case S::kFaulted: allowed = false; break;  // only clear_fault leaves Faulted
  }
  if (!allowed) fail_here("a tick made a transition the state machine does not have");
}

/// The skill across a tick. A tick that used its measurement runs its state's step before the law, so the
/// step's transition (Encoding -> Ready with the new skill, Adapting -> Ready with the learned repetition) may
/// be followed by a fault of the law in the same tick: Encoding | Adapting -> Faulted with the skill changed.
/// A stopped arm faults before the step, an arm not applying the torque ends the motion before it.
void check_skill_change_on_tick(const Snapshot& b, const Snapshot& a, bool stepped, bool not_applying) {
  using S = ControllerState;
  const bool ended = a.state == S::kReady || a.state == S::kFaulted;
  const bool encoded = stepped && b.state == S::kEncoding && ended;
  const bool learned = stepped && !not_applying && b.state == S::kAdapting && ended;
  if (b.has_skill && !a.has_skill) fail_here("has_skill went back to false");
  if (!b.has_skill && a.has_skill && !encoded) fail_here("a skill appeared outside Encoding -> Ready");
  if (same_skill(b, a)) {
    if (a.has_skill && a.repetitions != b.repetitions) fail_here("repetitions changed with the same blob");
    return;
  }
  if (encoded) {
    if (a.repetitions != 0) fail_here("an encoded demonstration's skill does not start at repetitions 0");
  } else if (learned) {
    if (a.repetitions != std::uint32_t(b.repetitions + 1)) fail_here("a learned repetition did not add exactly 1");
  } else {
    fail_here("the active skill changed outside Encoding -> Ready and Adapting -> Ready");
  }
  if (trace && a.state == S::kFaulted) std::fprintf(stderr, "  tick: the skill changed, then the law faulted\n");
}

/// One tick with input `in` and the checks around it; returns the torque in `tau`.
void checked_tick(const ControllerInput& in, bool non_finite_injected, Vec14& tau) {
  static ControllerOutput out;
  before = after;  // `after` is the controller as the last operation left it
  out.repetition = kUntouched;
  const Status s = controller.tick(in, out);
  take(after);
  bool stopped = false, all_applying = true;
  for (const ArmLink l : in.arm) {
    stopped = stopped || l == ArmLink::kStopped;
    all_applying = all_applying && applying(l);
  }
  if (s != out.status) fail_here("tick's result differs from out.status");
  if (out.state != after.state) fail_here("out.state differs from state()");
  if (out.last_error != after.last_error) fail_here("out.last_error differs from last_error()");
  if (!out.tau.allFinite()) fail_here("a tick wrote a non-finite torque");
  const ControlParams& cp = controller.params().control;
  for (int i = 0; i < int(config::kJoints); ++i) {
    const double m = std::fabs(cp.tau_max[i]);
    if (std::fabs(out.tau[i]) > m * (1 + 1e-12) + 1e-12) fail_here("a torque beyond tau_max");
  }
  const double step = (out.tau - check.tau_prev).cwiseAbs().maxCoeff();
  if (!check.rate_free && cp.tau_rate_max > 0) {
    const double bound = cp.tau_rate_max * cp.dt;
    if (step > bound * (1 + 1e-9) + 1e-12) {
      std::fprintf(stderr, "fuzz_controller: torque step %.9g Nm, limit %.9g Nm\n", step, bound);
      fail_here("a torque step beyond tau_rate_max dt");
    }
  }
  if (out.repetition != kUntouched) {  // the tick used its measurement and filled the whole output
    check.measured = true;
    if (out.repetition != std::uint32_t(after.repetitions + 1)) fail_here("out.repetition differs from skill().repetitions + 1");
    if (out.learning_pending != after.pending) fail_here("out.learning_pending differs from learning_pending()");
  }
  const bool non_finite = non_finite_injected || !in.q.allFinite() || !in.qd.allFinite();
  check_tick_transition(before, after, stopped, non_finite, out.repetition != kUntouched, !stopped && !all_applying);
  check_skill_change_on_tick(before, after, out.repetition != kUntouched && !stopped, !stopped && !all_applying);
  if (trace && before.state != after.state) {
    std::fprintf(stderr, "  tick: %s -> %s (%s)\n", name(before.state), name(after.state), to_string(after.last_error));
  }
  check.tau_prev = out.tau;
  check.rate_free = false;
  check.ticked = true;
  check.links_applying = all_applying && !stopped;
  check.links_stopped = stopped;
  last_input = in;
  tau = out.tau;
}

/// The plant one period on with torque tau and force F; an arm whose link does not apply the torque is held
/// by its own controller (monitoring) or brakes (stopped); a diverged plant is put back at home.
void step_plant(const Vec14& tau, const Vec3& F, const std::array<ArmLink, 2>& links) {
  const Vec14 q0 = plant.q;
  plant.step(tau, F);
  bool held = false;
  for (int a = 0; a < 2; ++a) {
    if (applying(links[std::size_t(a)])) continue;
    plant.q.segment<7>(7 * a) = q0.segment<7>(7 * a);
    plant.qd.segment<7>(7 * a).setZero();
    held = true;
  }
  if (!plant.q.allFinite() || !plant.qd.allFinite() || plant.qd.cwiseAbs().maxCoeff() > kPlantMaxSpeed) {
    if (trace) std::fprintf(stderr, "  plant diverged: back at home\n");
    plant = home_plant;
  } else if (held) {
    plant.update_task();
  }
}

Vec3 guide_force(const Vec3& target) {
  Vec3 F = 400.0 * (target - plant.x.p_a) - 40.0 * plant.v_a;
  if (F.norm() > 60.0) F *= 60.0 / F.norm();
  return F;
}

void checked_background(std::size_t max_samples) {
  before = after;  // `after` is the controller as the last operation left it
  std::size_t work = 12345;
  const Status s = controller.background_step(max_samples, work);
  take(after);
  if (s != Status::kOk && s != Status::kBusy) fail_here("background_step answered neither kOk nor kBusy");
  if (work > max_samples) fail_here("background_step did more than max_samples units of work");
  if (max_samples == 0 && (work != 0 || s != Status::kOk)) fail_here("background_step(0) did work");
  if (after.state != before.state || after.has_skill != before.has_skill || !same_skill(before, after) ||
      after.last_error != before.last_error) {
    fail_here("background_step changed the state, the skill or last_error");
  }
  if (max_samples > 0 && s == Status::kOk && after.pending) fail_here("background_step kOk with the job still in flight");
  if (s == Status::kBusy && !after.pending) fail_here("background_step kBusy with no job in flight");
}

// --- API calls ----------------------------------------------------------------------------------------------

/// The documented result of an API call from snapshot `before`: `from_ok` whether the state allows it,
/// `next` the state a kOk leads to.
void check_call(Op op, Status s, const Skill* given) {
  using S = ControllerState;
  const S b = before.state;
  const S hold = before.has_skill ? S::kReady : S::kIdle;
  bool from_ok = false;
  S next = b;
  switch (op) {
    case kOpStartDemonstration: from_ok = b == S::kIdle || b == S::kReady; next = S::kDemonstrating; break;
    case kOpStopDemonstration: from_ok = b == S::kDemonstrating; next = S::kEncoding; break;
    case kOpStartRepetition: from_ok = b == S::kReady; next = S::kCooperating; break;
    case kOpStartReturn: from_ok = b == S::kReady; next = S::kReturning; break;
    case kOpAbort:
      from_ok = b == S::kDemonstrating || b == S::kCooperating || b == S::kReturning || b == S::kEncoding ||
                b == S::kAdapting;
      next = hold;
      break;
    case kOpClearFault: from_ok = b == S::kFaulted; next = hold; break;
    default: from_ok = b == S::kIdle || b == S::kReady; next = S::kReady; break;  // reset_to_skill
  }
  if (trace) std::fprintf(stderr, "  -> %s, %s -> %s\n", to_string(s), name(b), name(after.state));
  if (!ok(s)) {
    if (after.state != before.state || after.has_skill != before.has_skill || !same_skill(before, after) ||
        after.last_error != before.last_error) {
      fail_here("a refused call changed the state, the skill or last_error");
    }
    const bool may_be_not_ready = op == kOpStartDemonstration;  // kNotReady before any measurement comes first
    if (!from_ok && s != Status::kWrongState && !(may_be_not_ready && s == Status::kNotReady)) {
      fail_here("a call the state forbids did not answer kWrongState");
    }
    return;
  }
  if (!from_ok) fail_here("a call the state forbids returned kOk");
  if (after.state != next) fail_here("a call's kOk led to another state than the documented one");
  const bool starts = op == kOpStartDemonstration || op == kOpStartRepetition || op == kOpStartReturn;
  if (starts && !check.links_applying) fail_here("a start_* call succeeded while the last tick had an arm not applying the torque");
  if (starts && !check.measured) fail_here("a start_* call succeeded before any tick since init had a usable measurement");
  if ((op == kOpStartRepetition || op == kOpStartReturn) && !before.has_skill) fail_here("a motion started without a skill");
  if (op == kOpClearFault) {
    if (check.links_stopped) fail_here("clear_fault succeeded while the last tick reported an arm stopped");
  }
  if (given != nullptr) {  // reset_to_skill
    if (!after.has_skill) fail_here("reset_to_skill kOk without a skill");
    std::size_t n = 0;
    if (!ok(save_skill(*given, scratch_blob2, sizeof scratch_blob2, n)) || n != after.blob_size ||
        std::memcmp(scratch_blob2, after.blob, n) != 0) {
      fail_here("reset_to_skill kOk but the active skill is not the given one");
    }
  } else if (after.has_skill != before.has_skill || !same_skill(before, after)) {
    fail_here("an API call other than reset_to_skill changed the skill");
  }
}

Status call(Op op) {
  switch (op) {
    case kOpStartDemonstration: return controller.start_demonstration();
    case kOpStopDemonstration: return controller.stop_demonstration();
    case kOpStartRepetition: return controller.start_repetition();
    case kOpStartReturn: return controller.start_return();
    case kOpAbort: return controller.abort();
    case kOpClearFault: return controller.clear_fault();
    default: return Status::kInvalidArgument;
  }
}

void checked_reset(const Skill& skill) {
  before = after;  // `after` is the controller as the last operation left it
  const Status s = controller.reset_to_skill(skill);
  take(after);
  const bool valid = documented_valid(skill);
  if (ok(s) && !valid) fail_here("reset_to_skill accepted a skill the documented rule refuses");
  if (!ok(s) && valid && (before.state == ControllerState::kIdle || before.state == ControllerState::kReady) &&
      !before.pending) {
    fail_here("reset_to_skill refused a valid skill in Idle or Ready with no job in flight");
  }
  check_call(kOpResetValid, s, &skill);
}

/// load_skill on `blob`: on failure the output is untouched; on success it is valid and saves to the same
/// bytes. Then reset_to_skill with it.
void checked_load_and_reset(const std::uint8_t* blob, std::size_t size) {
  scratch_skill = valid_skill;
  const Status l = load_skill(blob, size, scratch_skill);
  if (trace) std::fprintf(stderr, "  load_skill(%zu bytes) -> %s\n", size, to_string(l));
  if (!ok(l)) {
    if (!same_bits(scratch_skill, valid_skill)) fail_here("a failed load_skill changed its output");
    return;
  }
  if (!documented_valid(scratch_skill)) fail_here("load_skill accepted a skill the documented rule refuses");
  std::size_t n = 0;
  if (!ok(save_skill(scratch_skill, scratch_blob2, sizeof scratch_blob2, n)) || n != size ||
      std::memcmp(scratch_blob2, blob, n) != 0) {
    fail_here("a loaded skill does not save to the bytes it was loaded from");
  }
  checked_reset(scratch_skill);
}

/// The parameters of every input: the defaults, with a return of 0.05 s instead of 3 s so that a return and
/// its end fit an input's budget of periods.
ControllerParams base_params() {
  ControllerParams p;
  p.return_duration_s = 0.05;
  return p;
}

ControllerParams params_for(std::uint8_t variant) {
  ControllerParams p = base_params();
  if (variant & kVariantForceMode) p.control.mode = StiffnessMode::kForce;
  if (variant & kVariantNoSpeedAdaptation) p.adapt_speed = false;
  if (variant & kVariantOrientationVariance) p.track_orientation_variance = true;
  if (variant & kVariantNoJointLimits) p.joint_limits.gain = 0;
  if (variant & kVariantLeadBound) {
    p.lead_bound.free_lead_m = 0.015;
    p.lead_bound.stop_lead_m = 0.03;
  }
  return p;
}

void must(bool c, const char* what) {
  if (!c) {
    std::fprintf(stderr, "fuzz_controller: setup failed: %s\n", what);
    std::abort();
  }
}

/// The plant's measurement with both arms commanding.
ControllerInput plant_input() {
  ControllerInput in;
  in.q = plant.q;
  in.qd = plant.qd;
  return in;
}

/// One period on the simulation's schedule, unchecked (setup only).
void setup_period(const Vec3& F) {
  std::size_t work = 0;
  if (controller.learning_pending()) (void)controller.background_step(config::kEncodeSamplesPerSlice, work);
  static ControllerOutput out;
  (void)controller.tick(plant_input(), out);
  plant.step(out.tau, F);
}

/// The valid skill: a 0.4 s demonstration 4 cm to the side, encoded, and one repetition learned into it.
void make_valid_skill() {
  plant = home_plant;
  ControllerParams params = base_params();
  params.return_duration_s = 0.5;  // 4 cm back to the start before the repetition
  must(ok(controller.init(plant.model, params)), "init");
  setup_period(Vec3::Zero());
  const Vec3 start = plant.x.p_a;
  must(ok(controller.start_demonstration()), "start_demonstration");
  for (int i = 0; i < 400; ++i) {
    const double s = double(i) / 399.0, u = s * s * s * (10 - 15 * s + 6 * s * s);
    Vec3 F = 400.0 * (start + Vec3(0, -0.04 * u, 0) - plant.x.p_a) - 40.0 * plant.v_a;
    if (F.norm() > 60.0) F *= 60.0 / F.norm();
    setup_period(F);
  }
  must(ok(controller.stop_demonstration()), "stop_demonstration");
  for (int i = 0; i < 5000 && controller.state() == ControllerState::kEncoding; ++i) setup_period(Vec3::Zero());
  must(controller.state() == ControllerState::kReady, "encoding");
  for (int i = 0; i < 300; ++i) setup_period(Vec3::Zero());
  // back to the start, then one repetition
  must(ok(controller.start_return()), "start_return");
  for (int i = 0; i < 5000 && controller.state() == ControllerState::kReturning; ++i) setup_period(Vec3::Zero());
  must(ok(controller.start_repetition()), "start_repetition");
  for (int i = 0; i < 20000 && controller.state() != ControllerState::kReady; ++i) setup_period(Vec3::Zero());
  must(controller.state() == ControllerState::kReady && controller.skill().repetitions == 1, "repetition");
  valid_skill = controller.skill();
  std::size_t n = 0;
  must(ok(save_skill(valid_skill, valid_blob, sizeof valid_blob, n)) && n == kBlobSize, "save_skill");
  must(documented_valid(valid_skill), "the valid skill passes the documented rule");
}

/// A state to start an input from: the controller's bytes, the plant and the checker as a checked run left
/// them. The image is restored into the same object it was taken from, so the controller's pointers into
/// itself (the encoder's source, the update's grid) stay right; it is plain data apart from the two
/// lock-free 32-bit atomics of the learning handoff, which nothing else touches here.
struct Checkpoint {
  alignas(Controller) std::uint8_t image[sizeof(Controller)];
  test::ModelPlant plant;
  Checker check;
  Snapshot after;
  ControllerInput last_input;
};
Checkpoint checkpoints[kStartCount];
Vec3 home_p_a = Vec3::Zero();

void save_checkpoint(Checkpoint& c) {
  std::memcpy(c.image, static_cast<void*>(&controller), sizeof(Controller));
  c.plant = plant;
  c.check = check;
  c.after = after;
  c.last_input = last_input;
}

void restore_checkpoint(const Checkpoint& c) {
  std::memcpy(static_cast<void*>(&controller), c.image, sizeof(Controller));
  plant = c.plant;
  check = c.check;
  after = c.after;
  last_input = c.last_input;
}

/// A fresh controller (init) with the plant at home.
void start_fresh(const ControllerParams& params) {
  plant = home_plant;
  if (!ok(controller.init(plant.model, params))) {
    std::fprintf(stderr, "fuzz_controller: init refused the parameters\n");
    std::abort();
  }
  check = Checker{};
  take(after, true);
  last_input = plant_input();
}

/// Run the operations of `r` from the current state, at most `max_periods` control periods.
void run(Reader& r, int max_periods) {
  const std::uint8_t* data = r.data;
  const std::size_t size = r.size;
  int periods = 0;
  Vec14 tau = Vec14::Zero();
  while (!r.done() && periods < max_periods) {
    const Op op = Op(r.u8() % kOpCount);
    ++check.op;
    if (trace) std::fprintf(stderr, "op %zu: %d in %s\n", check.op, int(op), name(controller.state()));
    switch (op) {
      case kOpTick: {
        const std::uint8_t links = r.u8(), kind = std::uint8_t(r.u8() % kPerturbCount);
        const std::uint16_t mask = r.u16();
        const std::uint8_t target = std::uint8_t(r.u8() % 4), magnitude = r.u8();
        ControllerInput in = plant_input();
        in.arm = {ArmLink(links & 3u), ArmLink((links >> 2) & 3u)};
        for (int a = 0; a < 2; ++a) {  // a stale arm reports the last values it had
          if (in.arm[std::size_t(a)] != ArmLink::kStale) continue;
          in.q.segment<7>(7 * a) = last_input.q.segment<7>(7 * a);
          in.qd.segment<7>(7 * a) = last_input.qd.segment<7>(7 * a);
        }
        bool injected = false;
        in.has_tau_external = true;  // zero torques: nobody pushes (read only by the lead bound's gate)
        for (int j = 0; j < int(config::kJoints); ++j) {
          if (!(mask & (1u << j))) continue;
          if (target == 3) {  // optional input: any value, never a fault
            const double sign = (magnitude & 0x80u) ? -1.0 : 1.0;
            double& v = in.tau_external[j];
            switch (Perturbation(kind)) {
              case kPerturbNaN: v = std::numeric_limits<double>::quiet_NaN(); break;
              case kPerturbPlusInf: v = std::numeric_limits<double>::infinity(); break;
              case kPerturbMinusInf: v = -std::numeric_limits<double>::infinity(); break;
              case kPerturbHuge: v = sign * 1e30; break;
              case kPerturbOverflow: v = sign * 1e300; break;
              default: v = (double(magnitude) - 128.0) * 0.5; break;  // up to 64 Nm
            }
            continue;
          }
          for (int w = 0; w < 2; ++w) {
            if ((w == 0 && target == 1) || (w == 1 && target == 0)) continue;
            double& v = w == 0 ? in.q[j] : in.qd[j];
            const double prev = w == 0 ? last_input.q[j] : last_input.qd[j];
            const double sign = (magnitude & 0x80u) ? -1.0 : 1.0;
            switch (Perturbation(kind)) {
              case kPerturbNone: break;
              case kPerturbNaN: v = std::numeric_limits<double>::quiet_NaN(); injected = true; break;
              case kPerturbPlusInf: v = std::numeric_limits<double>::infinity(); injected = true; break;
              case kPerturbMinusInf: v = -std::numeric_limits<double>::infinity(); injected = true; break;
              case kPerturbHuge: v = sign * 1e30; break;
              case kPerturbOverflow: v = sign * 1e300; break;
              case kPerturbJump: v += (double(magnitude) - 128.0) * 0.01; break;
              case kPerturbFrozen: v = prev; break;
              case kPerturbSign: v = -v; break;
              case kPerturbTiny: v = sign * std::numeric_limits<double>::denorm_min(); break;
              case kPerturbCount: break;
            }
          }
        }
        checked_tick(in, injected, tau);
        step_plant(tau, Vec3::Zero(), in.arm);
        ++periods;
        break;
      }
      case kOpRun: {
        const std::uint8_t count = r.u8(), flags = r.u8();
        const auto off = [&r]() { return double(std::int8_t(r.u8())) * 0.001; };
        const double ox = off(), oy = off(), oz = off();
        const int n = (1 + count % 16) * ((flags & 1u) ? 8 : 1);
        const Vec3 target = home_p_a + Vec3(ox, oy, oz);
        for (int k = 0; k < n && periods < max_periods; ++k) {
          if (!(flags & 2u) && controller.learning_pending()) checked_background(config::kEncodeSamplesPerSlice);
          const ControllerInput in = plant_input();
          checked_tick(in, false, tau);
          step_plant(tau, (flags & 4u) ? guide_force(target) : Vec3::Zero(), in.arm);
          ++periods;
        }
        break;
      }
      case kOpBackground: {
        const unsigned long long m = kBackgroundSizes[r.u8() % kBackgroundSizeCount];
        checked_background(m > std::numeric_limits<std::size_t>::max() ? std::numeric_limits<std::size_t>::max()
                                                                       : std::size_t(m));
        break;
      }
      case kOpStartDemonstration:
      case kOpStopDemonstration:
      case kOpStartRepetition:
      case kOpStartReturn:
      case kOpAbort:
      case kOpClearFault: {
        before = after;  // `after` is the controller as the last operation left it
        const Status s = call(op);
        take(after);
        check_call(op, s, nullptr);
        break;
      }
      case kOpResetValid: checked_reset(valid_skill); break;
      case kOpResetFromBytes: {
        const std::size_t want = r.u16();
        const std::size_t n = want < size - r.at ? want : size - r.at;
        checked_load_and_reset(data + r.at, n);
        r.at += n;
        break;
      }
      case kOpResetFlipped: {
        std::memcpy(scratch_blob, valid_blob, kBlobSize);
        const int flips = 1 + r.u8() % 4;
        for (int k = 0; k < flips; ++k) {
          const std::size_t at = r.u16() % kBlobSize;
          scratch_blob[at] ^= r.u8();
        }
        if (r.u8() & 1u) {
          const std::uint32_t crc = crc32(scratch_blob, kBlobSize - 4);
          for (int i = 0; i < 4; ++i) scratch_blob[kBlobSize - 4 + std::size_t(i)] = std::uint8_t(crc >> (8 * i));
        }
        checked_load_and_reset(scratch_blob, kBlobSize);
        break;
      }
      case kOpResetMutated: {
        static double* fields[kMaxSkillFields];
        scratch_skill = valid_skill;
        const std::size_t count = skill_fields(scratch_skill, fields);
        const int changes = 1 + r.u8() % 4;
        for (int k = 0; k < changes; ++k) {
          const std::size_t f = r.u16() % (count + 1);
          const Value kind = Value(r.u8() % kValueCount);
          if (f == count) {
            scratch_skill.repetitions = repetitions_of(kind, scratch_skill.repetitions);
          } else {
            *fields[f] = value_of(kind, *fields[f]);
          }
        }
        if (r.u8() & 1u) {
          for (CartesianDmp* d : {&scratch_skill.absolute, &scratch_skill.relative}) {
            d->shape_basis = DmpShapeBasis::make(d->gains.alpha_x);
            d->speed_basis = DmpSpeedBasis::make(d->gains.alpha_x);
          }
        }
        checked_reset(scratch_skill);
        break;
      }
      case kOpResetRoundTrip: {
        if (!controller.has_skill()) break;
        std::size_t n = 0;
        if (!ok(save_skill(controller.skill(), scratch_blob, sizeof scratch_blob, n))) {
          fail_here("the active skill does not serialise");
        }
        checked_load_and_reset(scratch_blob, n);
        break;
      }
      case kOpCount: break;
    }
  }
  if (trace) {
    std::fprintf(stderr, "fuzz_controller: %zu operations, %d periods, final state %s, repetitions %u\n",
                 check.op, periods, name(controller.state()), unsigned(controller.skill().repetitions));
  }
}

/// Run a setup sequence of operations (checked like an input) and require the state it ends in.
void setup_run(const std::vector<std::uint8_t>& ops, ControllerState expected, const char* what) {
  Reader r{ops.data(), ops.size()};
  run(r, 1 << 30);
  must(controller.state() == expected, what);
}

/// The checkpoints, each from a checked run with the base parameters: Ready with the valid skill at home;
/// a guided demonstration of 0.3 s (no skill yet); the valid skill's repetition at 98 % of its phase grid.
void make_checkpoints() {
  start_fresh(base_params());
  save_checkpoint(checkpoints[kStartFresh]);
  setup_run({kOpRun, 0, 0, 0, 0, 0, kOpResetValid, kOpRun, 19, 0, 0, 0, 0}, ControllerState::kReady, "ready");
  save_checkpoint(checkpoints[kStartReady]);
  start_fresh(base_params());
  const std::uint8_t left = std::uint8_t(-30);  // 3 cm to the side, in 1 mm steps
  setup_run({kOpRun, 0, 0, 0, 0, 0, kOpStartDemonstration, kOpRun, 15, 5, 0, left, 0, kOpRun, 15, 5, 0, left, 0,
             kOpRun, 4, 5, 0, left, 0},
            ControllerState::kDemonstrating, "demonstrating");  // 128 + 128 + 40 periods: 30 samples
  must(controller.absolute_demonstration().size() == 30, "30 demonstration samples");
  save_checkpoint(checkpoints[kStartDemonstrating]);
  restore_checkpoint(checkpoints[kStartReady]);
  setup_run({kOpStartRepetition}, ControllerState::kCooperating, "cooperating");
  while (controller.state() == ControllerState::kCooperating &&
         controller.sampler().filled() < config::kPhaseBins * 49 / 50) {
    setup_run({kOpRun, 0, 0, 0, 0, 0}, ControllerState::kCooperating, "cooperating to 98 %");
  }
  save_checkpoint(checkpoints[kStartCooperating]);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  trace = std::getenv("COOP_FUZZ_TRACE") != nullptr;
  const bool trace_setup = trace;
  trace = false;
  home_p_a = home_plant.x.p_a;
  make_valid_skill();
  make_checkpoints();
  trace = trace_setup;
  if (trace) std::fprintf(stderr, "fuzz_controller: valid skill tau %.3f s, %u repetitions\n", valid_skill.absolute.tau,
                          unsigned(valid_skill.repetitions));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader r{data, size};
  const std::uint8_t first = r.u8();
  const Start start = Start(first % kStartCount);
  if (start == kStartFresh && (first >> 2) != 0) {
    start_fresh(params_for(std::uint8_t(first >> 2)));
  } else {
    restore_checkpoint(checkpoints[start]);
  }
  check.op = 0;
  if (trace) std::fprintf(stderr, "fuzz_controller: start %d in %s\n", int(start), name(controller.state()));
  run(r, kMaxPeriods);
  return 0;
}
