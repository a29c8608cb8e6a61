#include "coop/adapt/speed.hpp"

#include <cmath>

namespace coop {

Status validate(const SpeedParams& p) noexcept {
  const bool good = std::isfinite(p.lambda) && p.lambda > 0 && std::isfinite(p.tau_e) && p.tau_e > 0 &&
                    std::isfinite(p.nu_min) && p.nu_min > 0 && std::isfinite(p.nu_max) && p.nu_max >= p.nu_min &&
                    p.nu_min <= Scalar(1) && p.nu_max >= Scalar(1) && std::isfinite(p.max_rate) && p.max_rate > 0;
  return good ? Status::kOk : Status::kInvalidArgument;
}

void reset(SpeedState& s) noexcept { s = SpeedState{}; }

Scalar update_speed(SpeedState& s, const SpeedParams& p, const Vec3& t, const Vec3& p_al, const Vec3& p_am,
                    Scalar nu_l, Scalar dt, Status& status) noexcept {
  if (!t.allFinite() || !p_al.allFinite() || !p_am.allFinite() || !std::isfinite(nu_l) || !(nu_l > 0) ||
      !std::isfinite(dt) || !(dt > 0)) {
    status = Status::kNonFinite;
    return s.nu;
  }
  const Scalar e_zp = t.dot(p_al - p_am);  // tangential component of e_ap = p_a,l - p_a,m
  const Scalar a = dt / (p.tau_e + dt);    // first-order filter, exact for a step held over dt
  s.e_zp_filtered += a * (e_zp - s.e_zp_filtered);
  Scalar nu = std::exp(p.lambda * s.e_zp_filtered) * nu_l;  // (38)
  if (!s.started) {
    s.nu = nu_l;
    s.started = true;
  }
  const Scalar max_step = p.max_rate * dt;
  if (nu > s.nu + max_step) nu = s.nu + max_step;
  if (nu < s.nu - max_step) nu = s.nu - max_step;
  if (nu < p.nu_min) nu = p.nu_min;
  if (nu > p.nu_max) nu = p.nu_max;
  s.nu = nu;
  status = Status::kOk;
  return nu;
}

}  // namespace coop
