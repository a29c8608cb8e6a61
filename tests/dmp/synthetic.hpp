// The synthetic demonstration (docs/dmp.md): 5 s, minimum-jerk position over 0.6 m with a via point (a smooth
// lateral bump of 0.15 m through the middle), and a 90 degree rotation about a moving axis. Closed forms.
#pragma once

#include <cmath>
#include <cstddef>

#include <cstring>

#include "coop/dmp/cartesian_dmp.hpp"
#include "coop/dmp/demonstration.hpp"
#include "coop/math/quaternion.hpp"

namespace coop::test {

struct Synthetic {
  double T = 5.0;
  Vec3 p_start{0.4, -0.3, 0.2};
  Quat q_start = quat_from_rotation_vector(Vec3(0.3, -0.2, 0.1));

  static double mj(double s) { return s * s * s * (10 - 15 * s + 6 * s * s); }
  static double mj1(double s) { return 30 * s * s * (1 - s) * (1 - s); }
  static double mj2(double s) { return 60 * s - 180 * s * s + 120 * s * s * s; }

  double tau_of(double t) const { return std::fmin(std::fmax(t / T, 0.0), 1.0); }

  /// Position, velocity, acceleration at time t (clamped to [0, T]).
  void position(double t, Vec3& p, Vec3& v, Vec3& a) const {
    const double s = tau_of(t);
    const double g = s - s * s, g1 = 1 - 2 * s, g2 = -2;
    const double bump = 64 * g * g * g, bump1 = 64 * 3 * g * g * g1, bump2 = 64 * (6 * g * g1 * g1 + 3 * g * g * g2);
    const Vec3 D(0.48, 0.0, 0.36);  // |D| = 0.6 m
    const Vec3 B(0.0, 0.15, 0.0);   // via point: 0.15 m off the straight line at mid-time
    p = p_start + D * mj(s) + B * bump;
    v = (D * mj1(s) + B * bump1) / T;
    a = (D * mj2(s) + B * bump2) / (T * T);
  }
  Vec3 position(double t) const {
    Vec3 p, v, a;
    position(t, p, v, a);
    return p;
  }
  /// q(t) = exp(theta(s) k(s) / 2) * q_start, theta = 90 deg * mj(s), the axis k turning with mj(s) (at rest at
  /// both ends, so the motion starts and ends with zero angular velocity).
  Quat orientation(double t) const {
    const double s = tau_of(t);
    const double theta = 0.5 * M_PI * mj(s);
    const double turn = M_PI * mj(s);  // the axis turns by 180 degrees, starting and ending at rest
    Vec3 k(1.0, std::sin(turn), std::cos(turn) - 0.5);
    k.normalize();
    return quat_from_rotation_vector(theta * k) * q_start;
  }
  /// Angular velocity and acceleration by fine central differences (independent of the encoder's).
  void angular(double t, Vec3& w, Vec3& wd) const {
    const double h = 1e-4;
    const Quat q0 = orientation(t), qp = orientation(t + h), qm = orientation(t - h);
    w = orientation_error(qp, qm) / (2 * h);
    wd = (orientation_error(qp, q0) + orientation_error(qm, q0)) / (h * h);
  }
};

/// The synthetic demonstration sampled at `rate` Hz from t0, optionally with its derivatives.
class SyntheticDemo : public DemoSource {
 public:
  SyntheticDemo(const Synthetic& s, double rate, bool with_derivatives = false, double t0 = 1.5)
      : s_(s), rate_(rate), derivs_(with_derivatives), t0_(t0), n_(std::size_t(std::lround(s.T * rate)) + 1) {}
  std::size_t size() const noexcept override { return n_; }
  void sample(std::size_t k, DemoSample& out) const noexcept override {
    const double t = double(k) / rate_;
    out.t = t0_ + t;
    Vec3 v, a;
    s_.position(t, out.p, v, a);
    out.q = s_.orientation(t);
    if (k % 2 == 1) out.q = Quat(-out.q.w(), -out.q.x(), -out.q.y(), -out.q.z());  // hemisphere flips
    out.has_derivatives = derivs_;
    if (derivs_) {
      out.v = v;
      out.a = a;
      s_.angular(t, out.omega, out.omega_dot);
    }
  }

 private:
  Synthetic s_;
  double rate_;
  bool derivs_;
  double t0_;
  std::size_t n_;
};

/// Bit-for-bit equality of two parameter sets, field by field (struct padding excluded).
inline bool bitwise_equal(const CartesianDmp& a, const CartesianDmp& b) {
  auto same = [](const auto& u, const auto& v) { return std::memcmp(&u, &v, sizeof u) == 0; };
  return same(a.w_p, b.w_p) && same(a.w_o, b.w_o) && same(a.v, b.v) && same(a.p0, b.p0) && same(a.g_p, b.g_p) &&
         same(a.q0, b.q0) && same(a.g_o, b.g_o) && same(a.tau, b.tau) && same(a.gains.alpha_z, b.gains.alpha_z) &&
         same(a.gains.beta_z, b.gains.beta_z) && same(a.gains.alpha_x, b.gains.alpha_x) &&
         same(a.shape_basis.centres, b.shape_basis.centres) && same(a.shape_basis.widths, b.shape_basis.widths) &&
         same(a.speed_basis.centres, b.speed_basis.centres) && same(a.speed_basis.widths, b.speed_basis.widths);
}

}  // namespace coop::test
