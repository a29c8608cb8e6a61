// Speed adaptation (38) within a repetition.
#include <CppUTest/TestHarness.h>

#include <cmath>

#include "coop/adapt/speed.hpp"
#include "test_helpers.hpp"

using namespace coop;

TEST_GROUP(Speed){};

TEST(Speed, LagSlowsDownLeadSpeedsUpWithinBounds) {
  const SpeedParams p;
  CHECK(ok(validate(p)));
  const Vec3 t = Vec3::UnitX();
  const Vec3 p_l(0.5, 0, 0);
  for (double lag : {0.02, -0.02, 0.5, -0.5}) {
    SpeedState s;
    reset(s);
    Status st = Status::kOk;
    double nu = 1.0;
    for (int i = 0; i < 3000; ++i) {
      nu = update_speed(s, p, t, p_l, p_l - lag * t, 1.0, 0.001, st);  // measured behind (lag > 0) or ahead
      CHECK(ok(st));
      CHECK(nu >= p.nu_min && nu <= p.nu_max);
    }
    const double expected = std::min(p.nu_max, std::max(p.nu_min, std::exp(p.lambda * lag)));
    DOUBLES_EQUAL(expected, nu, 1e-6);
    if (lag > 0) CHECK(nu > 1.0);  // holding back: the command slows down (nu multiplies tau)
    if (lag < 0) CHECK(nu < 1.0);
  }
}

TEST(Speed, ReactsWithinTheSameRepetitionRateLimited) {
  const SpeedParams p;
  SpeedState s;
  reset(s);
  Status st = Status::kOk;
  const Vec3 t = Vec3::UnitY();
  double last = 1.0;
  int ticks_to_10_percent = -1;
  for (int i = 0; i < 1000; ++i) {
    const double nu = update_speed(s, p, t, Vec3(0, 0.3, 0), Vec3(0, 0.25, 0), 1.0, 0.001, st);  // 5 cm behind
    CHECK(std::abs(nu - last) <= p.max_rate * 0.001 + 1e-12);
    if (ticks_to_10_percent < 0 && nu >= 1.1) ticks_to_10_percent = i;
    last = nu;
  }
  // documented: filter tau_e = 50 ms, so a 5 cm lag raises nu by 10 % within ~40 ticks
  CHECK(ticks_to_10_percent > 0 && ticks_to_10_percent <= 60);
  // the tangential part only: an error across the path does not change nu
  SpeedState s2;
  reset(s2);
  for (int i = 0; i < 500; ++i) last = update_speed(s2, p, t, Vec3(0, 0.3, 0), Vec3(0.05, 0.3, 0.05), 1.3, 0.001, st);
  DOUBLES_EQUAL(1.3, last, 1e-12);
  // non-finite input keeps the last nu
  const double before = s2.nu;
  CHECK(update_speed(s2, p, t, Vec3(NAN, 0, 0), Vec3::Zero(), 1.0, 0.001, st) == before);
  CHECK(st == Status::kNonFinite);
}
