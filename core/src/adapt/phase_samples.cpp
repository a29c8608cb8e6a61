#include "coop/adapt/phase_samples.hpp"

#include <cmath>

#include "coop/math/quaternion.hpp"

namespace coop {

namespace {
bool unit(const Quat& q) noexcept { return q.coeffs().allFinite() && std::abs(q.norm() - Scalar(1)) <= Scalar(1e-6); }
Quat slerp_unit(const Quat& a, const Quat& b, Scalar u) noexcept {
  const Quat bb = same_hemisphere(b, a);
  return (quat_from_rotation_vector(u * rotation_vector(bb * conj(a))) * a).normalized();
}
}  // namespace

void PhaseSampler::reset(Scalar alpha_x) noexcept {
  for (PhaseBinMean& g : grid_) g = PhaseBinMean{};
  prev_ = PhaseTick{};
  s_prev_ = 0;
  has_prev_ = false;
  filled_ = 0;
  max_per_tick_ = 0;
  alpha_x_ = alpha_x;
}

Scalar PhaseSampler::nominal_time(Scalar x) const noexcept { return -std::log(x) / alpha_x_; }

Status PhaseSampler::add(const PhaseTick& t) noexcept {
  if (!std::isfinite(t.x) || !(t.x > Scalar(0)) || t.x > Scalar(1) || !t.p_l.allFinite() || !t.p_m.allFinite() ||
      !std::isfinite(t.nu) || !t.dp_rate.allFinite() || !unit(t.q_l) || !unit(t.q_m)) {
    return Status::kNonFinite;
  }
  const Scalar s_now = nominal_time(t.x);
  const Scalar ds = Scalar(1) / Scalar(kBins - 1);
  std::size_t count = 0;
  if (!has_prev_) {
    // The first tick fills the grid points at or before its phase (normally just k = 0 at x = 1).
    while (filled_ < kBins && Scalar(filled_) * ds <= s_now) {
      grid_[filled_] = PhaseBinMean{t.p_l, t.p_m, t.q_l, t.q_m, t.nu, t.dp_rate};
      ++filled_;
      ++count;
    }
    has_prev_ = true;
  } else if (s_now > s_prev_) {
    const Scalar span = s_now - s_prev_;
    while (filled_ < kBins && Scalar(filled_) * ds <= s_now) {
      const Scalar u = (Scalar(filled_) * ds - s_prev_) / span;  // in (0, 1]
      PhaseBinMean& g = grid_[filled_];
      g.p_l = prev_.p_l + u * (t.p_l - prev_.p_l);
      g.p_m = prev_.p_m + u * (t.p_m - prev_.p_m);
      g.q_l = slerp_unit(prev_.q_l, t.q_l, u);
      g.q_m = slerp_unit(prev_.q_m, t.q_m, u);
      g.nu = prev_.nu + u * (t.nu - prev_.nu);
      g.dp_rate = prev_.dp_rate + u * (t.dp_rate - prev_.dp_rate);
      ++filled_;
      ++count;
    }
  }
  if (count > max_per_tick_) max_per_tick_ = count;
  if (!has_prev_ || s_now >= s_prev_) {
    prev_ = t;
    s_prev_ = s_now;
  }
  return Status::kOk;
}

}  // namespace coop
