// The lead bound (coop/adapt/lead_bound.hpp) on a straight path: the projection, the lead, the gate g and its
// floor, the bounded search, the parameter checks.
#include <CppUTest/TestHarness.h>

#include <cmath>

#include "coop/adapt/lead_bound.hpp"
#include "coop/config.hpp"

using namespace coop;

namespace {

/// A sampler whose first `points` grid points lie on the x axis, 1 mm apart (p_l = (k mm, 0, 0)).
void fill_line(PhaseSampler& sampler, std::size_t points) {
  sampler.reset(config::kAlphaX);
  for (std::size_t k = 0; k < points; ++k) {
    const double s = double(k) / double(PhaseSampler::kBins - 1);
    PhaseTick t;
    t.x = std::exp(-config::kAlphaX * s);
    t.p_l = Vec3(1e-3 * double(k), 0, 0);
    t.p_m = t.p_l;
    CHECK(ok(sampler.add(t)));
  }
}

constexpr double kNoForce = NAN;  // the person's force not measured

}  // namespace

TEST_GROUP(LeadBound){};

TEST(LeadBound, TheGateFollowsTheLeadOfTheCommandOverThePlatesProjection) {
  static PhaseSampler sampler;  // large: static storage, as in firmware
  fill_line(sampler, 200);
  CHECK(sampler.filled() >= 199);
  LeadBoundParams p;
  p.gate = LeadBoundGate::kAlways;  // the lead alone
  p.free_lead_m = 0.02;
  p.stop_lead_m = 0.04;
  p.max_search_points = 1000;
  const Vec3 command(0.199, 0, 0);
  struct Case {
    double plate_x, lead, g;
  };
  // g = 1 - smooth(u) with smooth(u) = 10u^3 - 15u^4 + 6u^5; u = 0.5: g = 0.5
  const Case cases[] = {{0.199, 0.0, 1.0}, {0.179, 0.020, 1.0}, {0.169, 0.030, 0.5}, {0.159, 0.040, 0.01},
                        {0.100, 0.099, 0.01}};
  for (const Case& c : cases) {
    LeadBoundState st;
    Status status = Status::kWrongState;
    // the plate 5 mm off the path: the projection is along the path, not toward it
    const double g = update_lead_bound(st, p, sampler, command, Vec3(c.plate_x, 0.005, 0), kNoForce, status);
    CHECK(ok(status));
    DOUBLES_EQUAL(c.lead, st.lead_m, 1e-9);
    DOUBLES_EQUAL(c.g, g, 1e-9);
  }
  // off: the lead is measured, the gate stays open
  LeadBoundState st;
  Status status = Status::kWrongState;
  p.free_lead_m = 0;
  DOUBLES_EQUAL(1.0, update_lead_bound(st, p, sampler, command, Vec3(0.1, 0, 0), kNoForce, status), 0);
  DOUBLES_EQUAL(0.099, st.lead_m, 1e-9);
}

TEST(LeadBound, TheProjectionOnlyMovesForwardAndAtMostTheSearchWindowPerTick) {
  static PhaseSampler sampler;
  fill_line(sampler, 300);
  LeadBoundParams p;
  p.gate = LeadBoundGate::kAlways;
  p.free_lead_m = 0.01;
  p.stop_lead_m = 0.02;
  p.max_search_points = 32;
  LeadBoundState st;
  Status status = Status::kWrongState;
  const Vec3 command(0.299, 0, 0);
  (void)update_lead_bound(st, p, sampler, command, Vec3(0.250, 0, 0), kNoForce, status);
  CHECK_EQUAL(32u, st.k);  // 250 grid points ahead, 32 per tick
  for (int i = 0; i < 10; ++i) (void)update_lead_bound(st, p, sampler, command, Vec3(0.250, 0, 0), kNoForce, status);
  CHECK_EQUAL(250u, st.k);
  (void)update_lead_bound(st, p, sampler, command, Vec3(0.100, 0, 0), kNoForce, status);  // the plate went back
  CHECK_EQUAL(250u, st.k);  // the phase only decreases: the projection does not go back either
  // nothing sampled yet: g = 1
  static PhaseSampler empty;
  empty.reset(config::kAlphaX);
  LeadBoundState fresh;
  DOUBLES_EQUAL(1.0, update_lead_bound(fresh, p, empty, command, Vec3::Zero(), kNoForce, status), 0);
  // non-finite input: g = 1, kNonFinite, the projection kept
  DOUBLES_EQUAL(1.0, update_lead_bound(st, p, sampler, command, Vec3(NAN, 0, 0), kNoForce, status), 0);
  CHECK(status == Status::kNonFinite);
  CHECK_EQUAL(250u, st.k);
}

TEST(LeadBound, WithThePersonForceGateTheBoundActsOnlyAsFarAsThePersonHoldsBack) {
  static PhaseSampler sampler;
  fill_line(sampler, 200);
  LeadBoundParams p;  // the default gate: the person's force, 2 N to 5 N against the motion
  CHECK(p.gate == LeadBoundGate::kPersonForce);
  p.free_lead_m = 0.02;
  p.stop_lead_m = 0.04;
  p.max_search_points = 1000;
  const Vec3 command(0.199, 0, 0), plate(0.169, 0, 0);  // lead 3 cm: g = 0.5
  struct Case {
    double hold_force_N, h;
  };
  // h = smooth((F - 2) / 3): F = 3.5 N is u = 0.5, h = 0.5
  const Case cases[] = {{kNoForce, 0.0}, {-10.0, 0.0}, {2.0, 0.0}, {3.5, 0.5}, {5.0, 1.0}, {30.0, 1.0}};
  for (const Case& c : cases) {
    LeadBoundState st;
    Status status = Status::kWrongState;
    const double rate = update_lead_bound(st, p, sampler, command, plate, c.hold_force_N, status);
    CHECK(ok(status));
    DOUBLES_EQUAL(0.030, st.lead_m, 1e-9);  // the lead is measured whatever the gate
    DOUBLES_EQUAL(c.h, st.gate, 1e-12);
    DOUBLES_EQUAL(1.0 - c.h * (1.0 - 0.5), rate, 1e-9);
  }
  // a released plate far behind (nobody pulls): the command does not wait; a person pulling hard: it stops
  LeadBoundState st;
  Status status = Status::kWrongState;
  DOUBLES_EQUAL(1.0, update_lead_bound(st, p, sampler, command, Vec3(0.100, 0, 0), 0.0, status), 0);
  DOUBLES_EQUAL(p.min_rate_factor, update_lead_bound(st, p, sampler, command, Vec3(0.100, 0, 0), 20.0, status), 1e-15);
}

TEST(LeadBound, ParametersOutsideTheirRangesAreRefused) {
  CHECK(ok(validate(LeadBoundParams{})));  // off
  LeadBoundParams p;
  p.free_lead_m = 0.02;
  p.stop_lead_m = 0.04;
  CHECK(ok(validate(p)));
  p.stop_lead_m = 0.02;
  CHECK(validate(p) == Status::kInvalidArgument);  // stop must exceed free
  p.stop_lead_m = 0.04;
  p.free_lead_m = -0.01;
  CHECK(validate(p) == Status::kInvalidArgument);
  p.free_lead_m = NAN;
  CHECK(validate(p) == Status::kInvalidArgument);
  p = LeadBoundParams{};
  p.min_rate_factor = 0;
  CHECK(validate(p) == Status::kInvalidArgument);
  p.min_rate_factor = 1.5;
  CHECK(validate(p) == Status::kInvalidArgument);
  p = LeadBoundParams{};
  p.max_search_points = 0;
  CHECK(validate(p) == Status::kInvalidArgument);
  p = LeadBoundParams{};
  p.hold_force_full_N = p.hold_force_start_N;  // the gate must open over a range
  CHECK(validate(p) == Status::kInvalidArgument);
  p = LeadBoundParams{};
  p.hold_force_start_N = -1;
  CHECK(validate(p) == Status::kInvalidArgument);
  p = LeadBoundParams{};
  p.hold_force_full_N = NAN;
  CHECK(validate(p) == Status::kInvalidArgument);
  p = LeadBoundParams{};
  p.gate = static_cast<LeadBoundGate>(7);
  CHECK(validate(p) == Status::kInvalidArgument);
}
