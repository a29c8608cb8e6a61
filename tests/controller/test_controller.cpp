// Algorithm 1 as a state machine, end to end on the core's own dynamics as plant.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "coop/controller/controller.hpp"
#include "coop/math/quaternion.hpp"
#include "controller_rig.hpp"
#include "test_helpers.hpp"

using namespace coop;

namespace {

using Rig = test::ControllerRig;
using test::guide;

// A big object (static storage in firmware; on the heap in this test to keep the stack small).
std::unique_ptr<Rig> make_rig(bool track_orientation_variance = false,
                              StiffnessMode mode = StiffnessMode::kAcceleration,
                              const LeadBoundParams& lead_bound = LeadBoundParams{}, bool goal_from_settled_pose = true,
                              bool spread_from_impedance_force = false) {
  std::unique_ptr<Rig> r(new Rig);
  ControllerParams p;
  p.spread_from_impedance_force = spread_from_impedance_force;
  p.external_torques_include_object = false;  // the rig's torques are the person's alone (report_tau_external)
  p.track_orientation_variance = track_orientation_variance;
  p.lead_bound = lead_bound;
  p.goal_from_settled_pose = goal_from_settled_pose;
  p.control.mode = mode;  // kForce: the gains as N/m and N s/m, as the experiment runs them
  CHECK(ok(r->controller.init(r->plant.model, p)));
  (void)r->tick();
  r->start = r->plant.x.p_a;
  return r;
}

// The demonstration path: 0.2 m to the side, 5 cm forward, over a 12 cm hump, in 4 s (minimum-jerk).
// (The default layout's arms reach about 0.8 m: a path far forward would stretch them to the singularity.)
Vec3 demo_path(const Vec3& start, double s) {
  const double u = s * s * s * (10 - 15 * s + 6 * s * s);
  return start + Vec3(0.05 * u, -0.2 * u, 0.12 * std::sin(M_PI * u));
}


void demonstrate(Rig& r, double duration = 4.0) {
  CHECK(ok(r.controller.start_demonstration()));
  const int n = int(duration * 1000);
  for (int i = 0; i < n; ++i) (void)r.tick(guide(r, demo_path(r.start, double(i) / (n - 1))));
  for (int i = 0; i < 500; ++i) (void)r.tick(guide(r, demo_path(r.start, 1.0)));  // hold still at the end
  CHECK(ok(r.controller.stop_demonstration()));
  CHECK(r.controller.state() == ControllerState::kEncoding);
  std::size_t worst = 0;
  int ticks = 0;
  while (r.controller.state() == ControllerState::kEncoding && ticks < 20000) {
    (void)r.tick();
    worst = std::max(worst, r.work);
    ++ticks;
  }
  CHECK(r.controller.state() == ControllerState::kReady);
  CHECK(worst <= config::kEncodeSamplesPerSlice);  // bounded slices: counted, not timed
  CHECK(ticks > 1);                                   // really spread over several ticks
}

// One cooperative repetition; the person's force during it comes from `human` (may be zero).
template <typename Human>
int cooperate(Rig& r, Human human, std::size_t* worst_work = nullptr) {
  CHECK(ok(r.controller.start_repetition()));
  int ticks = 0;
  while (r.controller.state() != ControllerState::kReady && ticks < 60000) {
    (void)r.tick(human(r));
    if (worst_work) *worst_work = std::max(*worst_work, r.work);
    CHECK(r.out.tau.allFinite());
    if (r.controller.state() == ControllerState::kFaulted) {
      printf("faulted at tick %d: %s, tick status %s (nu %g x %g lead %g g %g)\n", ticks, to_string(r.controller.last_error()), to_string(r.out.status), r.out.nu, r.out.x, r.out.command_lead_m, r.out.phase_rate_factor);
      FAIL("faulted");
    }
    ++ticks;
  }
  CHECK(r.controller.state() == ControllerState::kReady);
  return ticks;
}

void go_back(Rig& r) {
  CHECK(ok(r.controller.start_return()));
  while (r.controller.state() == ControllerState::kReturning) (void)r.tick();
  for (int i = 0; i < 300; ++i) (void)r.tick();
}

}  // namespace

TEST_GROUP(Controller){};

TEST(Controller, ForbiddenTransitionsAreRefused) {
  auto r = make_rig();
  Controller& c = r->controller;
  CHECK(c.state() == ControllerState::kIdle);
  CHECK(c.stop_demonstration() == Status::kWrongState);
  CHECK(c.start_repetition() == Status::kWrongState);
  CHECK(c.start_return() == Status::kWrongState);
  CHECK(c.clear_fault() == Status::kWrongState);
  CHECK(c.abort() == Status::kWrongState);
  CHECK(ok(c.start_demonstration()));
  CHECK(c.start_demonstration() == Status::kWrongState);
  CHECK(c.start_repetition() == Status::kWrongState);
  CHECK(ok(c.abort()));  // no demonstration kept: back to idle
  CHECK(c.state() == ControllerState::kIdle);
  CHECK_FALSE(c.has_skill());
  ControllerParams bad;
  bad.zeta = 1.5;
  CHECK(c.init(r->plant.model, bad) == Status::kInvalidArgument);
  // the safety layer's parameters: each bad one refused, and the controller keeps the parameters it has
  const ControllerParams before = c.params();
  for (int which = 0; which < 6; ++which) {
    ControllerParams p = before;
    switch (which) {
      case 0: p.stiffness.max_rate = -1.0; break;
      case 1: p.stiffness.k_min = double(NAN); break;
      case 2: p.control.damping_ratio = 0.0; break;
      case 3: p.control.max_absolute_force_N = -60.0; break;
      case 4: p.control.max_relative_moment_Nm = double(INFINITY); break;
      default: p.control.tau_rate_max = -1000.0; break;
    }
    CHECK(c.init(r->plant.model, p) == Status::kInvalidArgument);
    CHECK(c.state() == ControllerState::kIdle);
    DOUBLES_EQUAL(before.stiffness.max_rate, c.params().stiffness.max_rate, 0.0);
    DOUBLES_EQUAL(before.control.damping_ratio, c.params().control.damping_ratio, 0.0);
    DOUBLES_EQUAL(before.control.max_absolute_force_N, c.params().control.max_absolute_force_N, 0.0);
    DOUBLES_EQUAL(before.control.tau_rate_max, c.params().control.tau_rate_max, 0.0);
  }
}

TEST(Controller, IdleHoldsTheArmsWithGravityCompensation) {
  auto r = make_rig();
  const Vec3 p0 = r->plant.x.p_a;
  for (int i = 0; i < 1000; ++i) CHECK(ok(r->tick()) || r->out.status == Status::kSaturated);
  CHECK((r->plant.x.p_a - p0).norm() < 2e-3);
}

// The whole of Algorithm 1 once, in either stiffness mode (the force mode with its damping from the task inertia;
// with (37)'s unit-mass damping this guided demonstration ended 1.9 cm from the path's end, beyond the 1 cm
// checked here).
void demonstration_encoding_cooperation_adaptation(StiffnessMode mode) {
  auto r = make_rig(false, mode);
  demonstrate(*r);
  CHECK(r->controller.has_skill());
  CHECK_EQUAL(1u, r->out.repetition);
  const CartesianDmp demo_skill = r->controller.skill().absolute;
  // the learned goal is where the demonstration ended
  CHECK((demo_skill.g_p - demo_path(r->start, 1.0)).norm() < 0.01);
  go_back(*r);
  CHECK((r->plant.x.p_a - demo_skill.p0).norm() < 0.01);

  // repetition 1 with nobody pushing: the robot replays the skill
  std::size_t worst = 0;
  double max_rel_err = 0;
  Mat3 last_K = Mat3::Zero();
  bool has_last_K = false;
  const int ticks = cooperate(*r, [&](Rig& rr) {
    max_rel_err = std::max(max_rel_err, rr.out.task.e_rp.norm());
    // along the path the stiffness is k_a,z at every tick of real motion (|v| >= eps_v, where (33) defines
    // the frame); below it the DMP's velocity direction may turn faster than K_ap's bounded step follows
    const StiffnessParams& sp = rr.controller.params().stiffness;
    const Vec3 t = rr.out.R_bp.col(2);
    if (rr.out.v_a >= sp.eps_v) DOUBLES_EQUAL(sp.k_az, t.dot(rr.out.K_ap * t), 1e-6);
    // and K_ap never changes by more than max_rate dt from one tick to the next
    if (has_last_K) CHECK((rr.out.K_ap - last_K).norm() <= sp.max_rate * rr.controller.params().control.dt * (1 + 1e-9));
    last_K = rr.out.K_ap;
    has_last_K = true;
    return Vec3(Vec3::Zero());
  }, &worst);
  CHECK(worst <= config::kEncodeSamplesPerSlice);
  CHECK(ticks > 3500);  // the demonstration took about 4.5 s
  CHECK(max_rel_err < 2e-3);  // the grip held
  CHECK_EQUAL(2u, r->out.repetition);
  CHECK_EQUAL(1u, r->controller.skill().repetitions);
  CHECK(r->controller.last_error() == Status::kOk);
  // the update moved the skill toward what was measured (which differs from the command a little)
  CHECK((r->controller.skill().absolute.g_p - demo_skill.g_p).norm() < 0.01);
}

TEST(Controller, DemonstrationEncodingCooperationAdaptation) {
  demonstration_encoding_cooperation_adaptation(StiffnessMode::kAcceleration);
}

TEST(Controller, DemonstrationEncodingCooperationAdaptationInTheForceMode) {
  demonstration_encoding_cooperation_adaptation(StiffnessMode::kForce);
}

// (30) with a real deviation: the person pushes the plate sideways with a constant force through the whole
// repetition (centimetres of deviation); the re-encoded goal is exactly
// p_a,l + zeta (p_a,m - p_a,l) of the last grid point, a move of zeta times the centimetres measured.
void goal_moves_by_zeta_times_the_measured_deviation(StiffnessMode mode, bool goal_from_settled_pose) {
  auto r = make_rig(false, mode, LeadBoundParams{}, goal_from_settled_pose);
  demonstrate(*r);
  go_back(*r);
  const Vec3 g_before = r->controller.skill().absolute.g_p;
  // a push of centimetres in either mode: 2 N against ~100 N/m, 20 N against ~100 1/s^2 times M_e; with the
  // settled pose the person pushes twice as hard once the phase has ended, so the plate settles elsewhere
  const double push_N = mode == StiffnessMode::kForce ? 2.0 : 20.0;
  bool posted = false;
  Vec3 p_settled = Vec3::Zero();
  (void)cooperate(*r, [&](Rig& rr) {
    if (!posted && rr.out.state == ControllerState::kAdapting && rr.out.learning_pending) {
      posted = true;  // the tick that posted the update: its measured pose is the goal sample
      p_settled = rr.out.task.p_a;
    }
    const bool after_x_min = rr.out.state == ControllerState::kAdapting;
    return Vec3(0, (goal_from_settled_pose && after_x_min ? 2.0 : 1.0) * push_N, 0);
  });
  CHECK(posted);
  const PhaseBinMean& last = r->controller.sampler().mean(PhaseSampler::kBins - 1);
  const Vec3 p_goal_sample = goal_from_settled_pose ? p_settled : last.p_m;
  if (goal_from_settled_pose) CHECK((p_settled - last.p_m).norm() > 0.002);  // the settling moved the plate
  const Vec3 delta_p = p_goal_sample - last.p_l;
  CHECK(delta_p.norm() > 0.005);
  const Vec3 expected_goal = last.p_l + r->controller.params().zeta * delta_p;
  COOP_CHECK_NEAR_MAT(expected_goal, r->controller.skill().absolute.g_p, 1e-9);
  CHECK((r->controller.skill().absolute.g_p - g_before).norm() > 0.5 * r->controller.params().zeta * delta_p.norm());
}

TEST(Controller, TheGoalMovesByZetaTimesTheMeasuredDeviation) {
  goal_moves_by_zeta_times_the_measured_deviation(StiffnessMode::kAcceleration, false);
}

TEST(Controller, TheGoalMovesByZetaTimesTheMeasuredDeviationInTheForceMode) {
  goal_moves_by_zeta_times_the_measured_deviation(StiffnessMode::kForce, false);
}

TEST(Controller, TheGoalMovesByZetaTowardWhereThePlateSettled) {
  goal_moves_by_zeta_times_the_measured_deviation(StiffnessMode::kAcceleration, true);
  goal_moves_by_zeta_times_the_measured_deviation(StiffnessMode::kForce, true);
}

TEST(Controller, TheSpreadFromTheImpedanceForceIsSampledFromTheLawsDampingAndStiffness) {
  // the person sways the plate across the path; with spread_from_impedance_force every grid point's dp_rate is
  // K_ap^-1 D_ap (p_m' - p_l') of the law one tick before the sample (interpolated in nominal time like p_m),
  // and zero without the option (the paper's (31))
  for (const bool force_spread : {false, true}) {
    auto r = make_rig(false, StiffnessMode::kForce, LeadBoundParams{}, true, force_spread);
    demonstrate(*r);
    go_back(*r);
    CHECK(ok(r->controller.start_repetition()));
    std::vector<std::pair<double, Vec3>> ticks;  // (nominal time of the sample, the expected rate term)
    int n = 0;
    while (r->controller.state() == ControllerState::kCooperating && n < 60000) {
      Vec3 expected = Vec3::Zero();  // the first sample: nothing from before the repetition
      if (r->out.state == ControllerState::kCooperating) {
        expected = r->out.K_ap.llt().solve(-(r->out.D_ap * r->out.task.e_av));
      }
      (void)r->tick(Vec3(0, 3.0 * std::sin(2 * M_PI * 1.5 * 1e-3 * n), 0));
      ticks.emplace_back(std::log(1.0 / r->out.x) / config::kAlphaX, expected);
      ++n;
    }
    CHECK(r->controller.sampler().complete());
    double worst = 0, largest = 0;
    std::size_t j = 1;
    for (std::size_t k = 1; k < PhaseSampler::kBins; ++k) {
      const double s_k = double(k) / double(PhaseSampler::kBins - 1);
      while (j + 1 < ticks.size() && ticks[j].first < s_k) ++j;
      const double u = (s_k - ticks[j - 1].first) / (ticks[j].first - ticks[j - 1].first);
      const Vec3 want = force_spread ? Vec3(ticks[j - 1].second + u * (ticks[j].second - ticks[j - 1].second))
                                     : Vec3(Vec3::Zero());
      const Vec3 got = r->controller.sampler().mean(k).dp_rate;
      worst = std::max(worst, (got - want).norm());
      largest = std::max(largest, got.norm());
    }
    CHECK(worst <= 1e-9);
    if (force_spread) {
      CHECK(largest > 1e-3);  // millimetres: the sway's velocity through the damping, over the stiffness
    } else {
      CHECK(largest == 0.0);
    }
  }
}

TEST(Controller, HoldingBackSlowsTheRepetitionAndTheNextOneIsLonger) {
  LeadBoundParams paper;  // (38) alone: its nu is the tick's
  paper.free_lead_m = 0;
  auto r = make_rig(false, StiffnessMode::kAcceleration, paper);
  demonstrate(*r);
  go_back(*r);
  const int free_ticks = cooperate(*r, [](Rig&) { return Vec3(Vec3::Zero()); });
  go_back(*r);
  // the person holds back: a force against the commanded direction of motion
  double max_nu = 0;
  const int held_ticks = cooperate(*r, [&](Rig& rr) {
    max_nu = std::max(max_nu, rr.out.nu);
    const Vec3 v = rr.out.reference.absolute.v;
    return Vec3(v.norm() > 1e-3 ? Vec3(-25.0 * v.normalized()) : Vec3(Vec3::Zero()));
  });
  CHECK(max_nu > 1.2);
  CHECK(max_nu <= r->controller.params().speed.nu_max + 1e-12);
  CHECK(held_ticks > free_ticks + 200);
  go_back(*r);
  // the learned speed profile now replays slower with nobody pushing
  const int next_ticks = cooperate(*r, [](Rig&) { return Vec3(Vec3::Zero()); });
  CHECK(next_ticks > free_ticks + 100);
}

TEST(Controller, WithTheLeadBoundTheCommandWaitsForAPersonWhoHoldsBack) {
  // the same person twice: from 30 % of the path on, holds the plate back for 1.5 s against the command's
  // direction; (38) alone lets the command run ahead by up to ln(nu_max) / lambda, the lead bound stops it
  // near stop_lead_m. The arms report the person's force (external joint torques): the default gate opens on it.
  int held = 0;
  Vec3 direction = Vec3::Zero();
  auto hold_back = [&](Rig& rr) {
    const double progress = std::log(1.0 / rr.out.x) / config::kAlphaX;
    const Vec3 v = rr.out.reference.absolute.v;
    if (progress > 0.3 && held == 0 && v.norm() > 1e-3) direction = v.normalized();
    const bool holding = progress > 0.3 && held < 1500;
    if (holding) ++held;
    return Vec3(holding ? Vec3(-25.0 * direction) : Vec3(Vec3::Zero()));
  };
  double lead_max[2] = {0, 0}, rate_min[2] = {1, 1};
  int ticks[2] = {0, 0};
  for (int bounded = 0; bounded < 2; ++bounded) {
    held = 0;
    LeadBoundParams lb;
    lb.free_lead_m = 0;  // off: (38) alone
    if (bounded) {
      lb.free_lead_m = 0.008;
      lb.stop_lead_m = 0.015;
    }
    auto r = make_rig(false, StiffnessMode::kAcceleration, lb);
    r->report_tau_external = true;
    demonstrate(*r);
    go_back(*r);
    ticks[bounded] = cooperate(*r, [&](Rig& rr) {
      // while the person holds back (after it, nobody pulls: the gate lets the command go on)
      if (held > 0 && held < 1500) lead_max[bounded] = std::max(lead_max[bounded], rr.out.command_lead_m);
      rate_min[bounded] = std::min(rate_min[bounded], rr.out.phase_rate_factor);
      return hold_back(rr);
    });
  }
  printf("\n  held back: lead %.1f mm (38) alone, %.1f mm bounded (g >= %.3f); %d / %d ticks\n", 1e3 * lead_max[0],
         1e3 * lead_max[1], rate_min[1], ticks[0], ticks[1]);
  DOUBLES_EQUAL(1.0, rate_min[0], 0);  // off: the command never waits
  CHECK(lead_max[0] > 0.022);           // (38) alone runs away from the person (27 mm measured)
  // bounded: within the stopping lead, plus what the floor g = 0.01 lets the command creep in the 1.5 s (< 1 mm)
  CHECK(lead_max[1] < 0.015 + 0.001);
  CHECK(rate_min[1] < 0.1);             // the phase really stopped for a while
  CHECK(ticks[1] > ticks[0]);           // the command waited, so the repetition took longer
}

TEST(Controller, TheLeadBoundsGateReadsThePersonsForceAndLetsAPlateNobodyPushesGo) {
  // the person's force against the command's direction, from the external joint torques, is -t . F to the
  // regularisation's 1e-6; a plate that lags with nobody pushing (no force) never makes the command wait with
  // the person-force gate, and with the lead alone (kAlways) it waits, still after 12 s: the command stops at
  // the lead where the robot's pull no longer brings the plate (the release of docs/adaptation.md)
  LeadBoundParams lb;
  lb.free_lead_m = 0.0004;  // small: the rig's frictionless plant lags the command by about a millimetre only
  lb.stop_lead_m = 0.0008;
  double worst_force = 0, largest_force = 0;
  auto r = make_rig(false, StiffnessMode::kAcceleration, lb);
  r->report_tau_external = true;
  demonstrate(*r);
  go_back(*r);
  Vec3 F_prev = Vec3::Zero();
  (void)cooperate(*r, [&](Rig& rr) {
    if (rr.out.state == ControllerState::kCooperating) {
      CHECK(rr.out.person_force_measured);
      const double expected = -rr.out.R_bp.col(2).dot(F_prev);
      worst_force = std::max(worst_force, std::abs(rr.out.person_hold_force_N - expected));
      largest_force = std::max(largest_force, std::abs(expected));
    }
    const Vec3 v = rr.out.reference.absolute.v;
    F_prev = Vec3(v.norm() > 1e-3 ? Vec3(6.0 * v.normalized() + Vec3(0, 3, 0)) : Vec3(Vec3::Zero()));  // pushing along
    return F_prev;
  });
  CHECK(largest_force > 5.0);
  CHECK(worst_force <= 1e-4 * largest_force);
  double rate_min[2] = {1, 1}, lead_max[2] = {0, 0};
  int ticks[2] = {0, 0};
  for (const LeadBoundGate gate : {LeadBoundGate::kPersonForce, LeadBoundGate::kAlways}) {
    lb.gate = gate;
    auto q = make_rig(false, StiffnessMode::kAcceleration, lb);
    q->report_tau_external = true;
    demonstrate(*q);
    go_back(*q);
    const int i = gate == LeadBoundGate::kAlways ? 1 : 0;
    CHECK(ok(q->controller.start_repetition()));
    for (; ticks[i] < 12000 && q->controller.state() != ControllerState::kReady; ++ticks[i]) {
      (void)q->tick();
      rate_min[i] = std::min(rate_min[i], q->out.phase_rate_factor);
      lead_max[i] = std::max(lead_max[i], q->out.command_lead_m);
    }
    // the gate: the repetition ends as (38) alone would (4.7 s); the lead alone: still waiting after 12 s
    CHECK(q->controller.state() == (i == 0 ? ControllerState::kReady : ControllerState::kCooperating));
  }
  printf("\n  nobody pushing: lead %.1f / %.1f mm, rate factor >= %.3f / %.3f, %d / %d ticks (person-force gate / lead "
         "alone)\n", 1e3 * lead_max[0], 1e3 * lead_max[1], rate_min[0], rate_min[1], ticks[0], ticks[1]);
  CHECK(lead_max[0] > lb.stop_lead_m);  // the plate does lag the command
  DOUBLES_EQUAL(1.0, rate_min[0], 0);   // the gate stays shut: the command never waits
  CHECK(rate_min[1] < 0.5);             // on the lead alone it waits for a plate nobody brings
}

TEST(Controller, NonFiniteMeasurementFaultsWithSafeTorques) {
  auto r = make_rig();
  ControllerInput in;
  in.q = r->plant.q;
  in.qd = r->plant.qd;
  in.q(3) = NAN;
  ControllerOutput out;
  CHECK(r->controller.tick(in, out) == Status::kFallback);
  CHECK(out.tau.allFinite());
  CHECK(r->controller.state() == ControllerState::kFaulted);
  CHECK(r->controller.last_error() == Status::kNonFinite);
  CHECK(r->controller.start_demonstration() == Status::kWrongState);
  (void)r->tick();
  CHECK(ok(r->controller.clear_fault()));
  CHECK(r->controller.state() == ControllerState::kIdle);
}

TEST(Controller, OrientationVarianceAdaptsTheRotationalStiffnessWhenEnabled) {
  for (bool track : {false, true}) {
    auto r = make_rig(track);
    demonstrate(*r);
    go_back(*r);
    (void)cooperate(*r, [](Rig&) { return Vec3(Vec3::Zero()); });  // no deviation: Sigma_o shrinks
    go_back(*r);
    double max_kaq = 0;
    (void)cooperate(*r, [&](Rig& rr) {
      max_kaq = std::max(max_kaq, rr.out.K_aq.maxCoeff());
      return Vec3(Vec3::Zero());
    });
    go_back(*r);  // Returning and Ready: the rotational stiffness goes back to the configured one
    const ControllerParams& p = r->controller.params();
    const double k0 = p.gains.K_aq.maxCoeff();
    // neither matrix ever steps, at a state change included: K_ap by max_rate dt, K_aq by factor_rate k0 dt
    CHECK(r->max_K_ap_step <= p.stiffness.max_rate * p.control.dt * (1 + 1e-9));
    CHECK(r->max_K_aq_step <= p.orientation_stiffness.factor_rate * k0 * p.control.dt * (1 + 1e-9));
    if (track) {
      CHECK(max_kaq > 1.3 * k0);  // (1 - zeta) Sigma_o: the factor rises above 1 where moving
      CHECK(max_kaq <= p.orientation_stiffness.max_factor * k0 + 1e-9);
      for (int i = 0; i < 3000; ++i) (void)r->tick();
      COOP_CHECK_NEAR_MAT(p.gains.K_aq, r->out.K_aq, 1e-9 * k0);  // Ready holds the configured gains
    } else {
      DOUBLES_EQUAL(k0, max_kaq, 1e-12);  // off by default: the configured gain
    }
  }
}

// Past the demonstration's phase range (Adapting, x < exp(-alpha_x)) the relative DMP has nothing left to
// replay: the relative reference holds where the replay ended, at rest, while the absolute one finishes its
// motion. The same relative DMP, stepped on from there, keeps moving (its last kernels' forcing term): the hold is
// what keeps the hands' relative pose, not a DMP that happens to be at rest.
TEST(Controller, TheRelativeReferenceHoldsPastTheDemonstrationsPhaseRange) {
  auto r = make_rig();
  demonstrate(*r);
  go_back(*r);
  const CartesianDmp relative = r->controller.skill().relative;
  const double x_end = std::exp(-relative.gains.alpha_x);
  bool adapting = false;
  int adapting_ticks = 0;
  Vec3 p_r_held = Vec3::Zero();
  Quat q_r_held = Quat::Identity();
  double p_r_moved = 0, q_r_moved = 0, v_r_max = 0, x_first = 0;
  (void)cooperate(*r, [&](Rig& rr) {
    if (rr.out.state == ControllerState::kAdapting) {
      const TaskReference& rel = rr.out.reference.relative;
      if (!adapting) {
        adapting = true;
        p_r_held = rel.p;
        q_r_held = rel.q;
        x_first = rr.out.x;
      }
      ++adapting_ticks;
      p_r_moved = std::max(p_r_moved, (rel.p - p_r_held).norm());
      q_r_moved = std::max(q_r_moved, (rel.q.coeffs() - q_r_held.coeffs()).norm());
      v_r_max = std::max({v_r_max, rel.v.norm(), rel.a.norm(), rel.w.norm(), rel.w_dot.norm()});
    }
    return Vec3::Zero();
  });
  CHECK(adapting);
  CHECK(adapting_ticks > 50);
  CHECK(x_first < x_end);
  DOUBLES_EQUAL(0.0, p_r_moved, 1e-15);
  DOUBLES_EQUAL(0.0, q_r_moved, 1e-15);
  DOUBLES_EQUAL(0.0, v_r_max, 1e-15);
  // the relative DMP itself, replayed from x = 1 to the end of its range and then on for as long as Adapting lasted
  DmpState s;
  dmp_start(relative, s);
  DmpOutput o;
  while (s.x >= x_end) CHECK(ok(dmp_step(relative, s, config::kControlPeriod_s, SpeedCommand::override_nu(1), o)));
  const Vec3 p_end = o.p;
  for (int i = 0; i < adapting_ticks; ++i)
    CHECK(ok(dmp_step(relative, s, config::kControlPeriod_s, SpeedCommand::override_nu(1), o)));
  printf("relative DMP past its range: %.3g m in %d ticks; the reference held to %.1g m\n", (o.p - p_end).norm(),
         adapting_ticks, p_r_moved);
  CHECK((o.p - p_end).norm() > 1e-7);
}
