#include "coop/dmp/encoder.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace coop {
namespace {

/// Weights of the first and second derivative at s_e of the quadratic through (s_0, s_1, s_2).
void quadratic_derivative_weights(const Scalar s[3], Scalar s_e, Scalar d1[3], Scalar d2[3]) noexcept {
  const Scalar den0 = (s[0] - s[1]) * (s[0] - s[2]);
  const Scalar den1 = (s[1] - s[0]) * (s[1] - s[2]);
  const Scalar den2 = (s[2] - s[0]) * (s[2] - s[1]);
  d1[0] = (Scalar(2) * s_e - s[1] - s[2]) / den0;
  d1[1] = (Scalar(2) * s_e - s[0] - s[2]) / den1;
  d1[2] = (Scalar(2) * s_e - s[0] - s[1]) / den2;
  d2[0] = Scalar(2) / den0;
  d2[1] = Scalar(2) / den1;
  d2[2] = Scalar(2) / den2;
}

bool quat_norm_ok(const Quat& q) noexcept { return std::abs(q.norm() - Scalar(1)) <= kDemoQuaternionNormTolerance; }

}  // namespace

Status DmpEncoder::start_common(const DmpGains& gains, std::size_t count, std::size_t min_count) noexcept {
  stage_ = Stage::kIdle;
  error_ = Status::kNotReady;
  if (count < min_count) return fail(Status::kTooFewSamples);
  const Status s = make_dmp(gains, Scalar(1), result_);
  if (!ok(s)) return fail(s);
  total_ = count;
  read_ = 0;
  emitted_ = 0;
  A_.setZero();
  b_p_.setZero();
  b_o_.setZero();
  A_nu_.setZero();
  b_nu_.setZero();
  nu_seen_min_ = Scalar(1);
  nu_seen_max_ = Scalar(1);
  return Status::kOk;
}

Status DmpEncoder::begin(const DemoSource& demo, const DmpGains& gains) noexcept {
  demo_ = nullptr;
  phase_ = nullptr;
  const std::size_t n = demo.size();
  Status s = start_common(gains, n, kDmpShapeKernels);
  if (!ok(s)) return s;
  if (demo.truncated()) return fail(Status::kCapacityExceeded);  // e.g. an overflowed DemoBuffer
  DemoSample first, last;
  demo.sample(0, first);
  demo.sample(n - 1, last);
  if (!std::isfinite(first.t) || !std::isfinite(last.t) || !first.p.allFinite() || !last.p.allFinite() ||
      !all_finite(first.q) || !all_finite(last.q)) {
    return fail(Status::kNonFinite);
  }
  if (!quat_norm_ok(first.q) || !quat_norm_ok(last.q)) return fail(Status::kBadQuaternion);
  const Scalar duration = last.t - first.t;
  if (duration == Scalar(0)) return fail(Status::kZeroDuration);
  if (!(duration > Scalar(0))) return fail(Status::kNonIncreasingTime);
  result_.tau = duration;  // tau = demonstration duration
  result_.p0 = first.p;
  result_.q0 = first.q.normalized();
  result_.g_p = last.p;                 // goal = last sample
  result_.g_o = last.q.normalized();    // its hemisphere is fixed at the end (continuity chain)
  t_first_ = first.t;
  demo_ = &demo;
  stage_ = Stage::kAccumulating;
  return Status::kOk;
}

Status DmpEncoder::begin(const PhaseSource& samples, Scalar tau, const DmpGains& gains) noexcept {
  demo_ = nullptr;
  phase_ = nullptr;
  const std::size_t n = samples.size();
  const std::size_t min_count = kDmpShapeKernels > kDmpSpeedKernels ? kDmpShapeKernels : kDmpSpeedKernels;
  Status s = start_common(gains, n, min_count);
  if (!ok(s)) return s;
  if (!std::isfinite(tau)) return fail(Status::kNonFinite);
  if (tau == Scalar(0)) return fail(Status::kZeroDuration);
  if (!(tau > Scalar(0))) return fail(Status::kInvalidArgument);
  PhaseSample first, last;
  samples.sample(0, first);
  samples.sample(n - 1, last);
  if (!first.p.allFinite() || !last.p.allFinite() || !all_finite(first.q) || !all_finite(last.q)) {
    return fail(Status::kNonFinite);
  }
  if (!quat_norm_ok(first.q) || !quat_norm_ok(last.q)) return fail(Status::kBadQuaternion);
  result_.tau = tau;
  result_.p0 = first.p;
  result_.q0 = first.q.normalized();
  result_.g_p = last.p;
  result_.g_o = last.q.normalized();
  ds_ = tau / Scalar(n - 1);
  phase_ = &samples;
  stage_ = Stage::kAccumulating;
  return Status::kOk;
}

Status DmpEncoder::read_node(std::size_t k, Node& nd) noexcept {
  Vec3 p;
  Quat q;
  if (demo_ != nullptr) {
    DemoSample smp;
    demo_->sample(k, smp);
    if (!std::isfinite(smp.t) || !smp.p.allFinite() || !all_finite(smp.q)) return Status::kNonFinite;
    if (smp.has_derivatives &&
        (!smp.v.allFinite() || !smp.a.allFinite() || !smp.omega.allFinite() || !smp.omega_dot.allFinite())) {
      return Status::kNonFinite;
    }
    nd.s = smp.t - t_first_;
    nd.x = std::exp(-result_.gains.alpha_x * nd.s / result_.tau);  // phase at nu = 1
    nd.nu = 1;
    nd.has_derivatives = smp.has_derivatives;
    nd.v = smp.v;
    nd.a = smp.a;
    nd.omega = smp.omega;
    nd.omega_dot = smp.omega_dot;
    p = smp.p;
    q = smp.q;
  } else {
    PhaseSample smp;
    phase_->sample(k, smp);
    if (!smp.p.allFinite() || !all_finite(smp.q) || !std::isfinite(smp.nu)) return Status::kNonFinite;
    if (!(smp.nu > 0)) return Status::kInvalidArgument;
    nd.s = ds_ * Scalar(k);  // nominal time s = -tau ln(x) / alpha_x on the grid
    nd.x = phase_grid_point(k, total_, result_.gains.alpha_x);
    nd.nu = smp.nu;
    nd.has_derivatives = false;
    p = smp.p;
    q = smp.q;
  }
  if (!quat_norm_ok(q)) return Status::kBadQuaternion;
  nd.p = p;
  nd.q = q.normalized();
  return Status::kOk;
}

Status DmpEncoder::ensure_read(std::size_t k) noexcept {
  while (read_ <= k) {
    Node nd;
    const Status s = read_node(read_, nd);
    if (!ok(s)) return s;
    if (read_ > 0) {
      const Node& prev = node(read_ - 1);
      if (!(nd.s > prev.s)) return Status::kNonIncreasingTime;
      nd.q = same_hemisphere(nd.q, prev.q);  // hemisphere continuity
    }
    window_[read_ % 3] = nd;
    ++read_;
  }
  return Status::kOk;
}

void DmpEncoder::accumulate(std::size_t i) noexcept {
  // 3-point stencil: one-sided at the ends, central inside.
  std::size_t first = (i == 0) ? 0 : i - 1;
  if (i + 1 >= total_) first = total_ - 3;
  const Node* st[3] = {&node(first), &node(first + 1), &node(first + 2)};
  const Node& c = node(i);
  Vec3 v, a, omega, omega_dot;
  if (c.has_derivatives) {
    v = c.v;
    a = c.a;
    omega = c.omega;
    omega_dot = c.omega_dot;
  } else {
    const Scalar s[3] = {st[0]->s, st[1]->s, st[2]->s};
    Scalar d1[3], d2[3];
    quadratic_derivative_weights(s, c.s, d1, d2);
    v.setZero();
    a.setZero();
    omega.setZero();
    omega_dot.setZero();
    for (int j = 0; j < 3; ++j) {
      v += d1[j] * st[j]->p;
      a += d2[j] * st[j]->p;
      // Orientation in the tangent space at q_i: q_j = exp(r_j / 2) * q_i, r_i = 0; at r = 0 the
      // derivatives of r are omega and omega' (base frame).
      const Vec3 r = orientation_error(st[j]->q, c.q);
      omega += d1[j] * r;
      omega_dot += d2[j] * r;
    }
  }
  const DmpGains& k = result_.gains;
  const Scalar tau = result_.tau;
  // Targets with nu = 1 in nominal time (phase mode: s is nominal time, nu cancels; docs/dmp.md).
  const Vec3 f_p = tau * tau * a - k.alpha_z * (k.beta_z * (result_.g_p - c.p) - tau * v);
  const Vec3 f_o = tau * tau * omega_dot - k.alpha_z * (k.beta_z * orientation_error(result_.g_o, c.q) - tau * omega);

  ShapeVector phi;
  result_.shape_basis.normalised(c.x, phi);
  const ShapeVector r = phi * c.x;  // regressor of (7), (8)
  A_.noalias() += r * r.transpose();
  b_p_.noalias() += r * f_p.transpose();
  b_o_.noalias() += r * f_o.transpose();
  if (phase_ != nullptr) {  // (10): nu - 1 = phi_M . v
    DmpSpeedBasis::Vector phi_m;
    result_.speed_basis.normalised(c.x, phi_m);
    A_nu_.noalias() += phi_m * phi_m.transpose();
    b_nu_.noalias() += phi_m * (c.nu - Scalar(1));
    if (c.nu < nu_seen_min_) nu_seen_min_ = c.nu;
    if (c.nu > nu_seen_max_) nu_seen_max_ = c.nu;
  }
}

Status DmpEncoder::solve() noexcept {
  // Factorised in the encoder's own workspace (llt_, llt_nu_): a 25 x 25 matrix and its factor as locals
  // would take 14 kB of the board's 16 KiB stack budget.
  const Scalar lambda = kRidge * A_.trace() / Scalar(kDmpShapeKernels);
  llt_.compute(A_ + lambda * NormalMatrix::Identity());
  const Eigen::LLT<NormalMatrix>& llt = llt_;
  if (llt.info() != Eigen::Success) return Status::kSingular;
  // Column by column: Eigen's matrix right-hand-side solve compiles in a heap fallback for its workspace.
  for (int c = 0; c < 3; ++c) {
    result_.w_p.col(c) = llt.solve(b_p_.col(c));
    result_.w_o.col(c) = llt.solve(b_o_.col(c));
  }
  if (phase_ != nullptr) {
    llt_nu_.compute(A_nu_ + (kRidge * A_nu_.trace() / Scalar(kDmpSpeedKernels)) * SpeedMatrix::Identity());
    if (llt_nu_.info() != Eigen::Success) return Status::kSingular;
    result_.v = llt_nu_.solve(b_nu_);
    // Least squares can ring past a steep change of the sampled nu (a person holding back hard) and give
    // weights with 1 + v_j <= 0. The normalised basis makes nu(x) a convex combination of 1 + v_j, so
    // clamping every weight into the sampled range keeps nu(x) inside it, and positive.
    result_.v = result_.v.cwiseMax(nu_seen_min_ - Scalar(1)).cwiseMin(nu_seen_max_ - Scalar(1));
  } else {
    result_.v.setZero();  // demonstration: nu = 1
  }
  return Status::kOk;
}

Status DmpEncoder::step(std::size_t max_samples) noexcept {
  if (stage_ == Stage::kIdle) return Status::kNotReady;
  if (stage_ == Stage::kFailed) return error_;
  if (stage_ == Stage::kDone) return Status::kOk;
  if (stage_ == Stage::kSolving) {
    if (max_samples == 0) return Status::kBusy;
    const Status s = solve();
    if (!ok(s)) return fail(s);
    const Status v = validate_dmp(result_);
    if (!ok(v)) return fail(v);
    stage_ = Stage::kDone;
    error_ = Status::kOk;
    return Status::kOk;
  }
  std::size_t work = 0;
  while (work < max_samples && emitted_ < total_) {
    const std::size_t i = emitted_;
    const std::size_t need = (i == 0) ? 2 : ((i + 1 < total_) ? i + 1 : i);
    const Status s = ensure_read(need);
    if (!ok(s)) return fail(s);
    if (i == 0) result_.q0 = node(0).q;  // the chain starts at the first sample (normalised)
    accumulate(i);
    ++emitted_;
    ++work;
  }
  if (emitted_ == total_) {
    result_.g_o = node(total_ - 1).q;  // goal on the chain's hemisphere
    stage_ = Stage::kSolving;
  }
  return Status::kBusy;
}

Status DmpEncoder::encode(const DemoSource& demo, const DmpGains& gains) noexcept {
  Status s = begin(demo, gains);
  if (!ok(s)) return s;
  do {
    s = step(total_);
  } while (s == Status::kBusy);
  return s;
}

Status DmpEncoder::encode(const PhaseSource& samples, Scalar tau, const DmpGains& gains) noexcept {
  Status s = begin(samples, tau, gains);
  if (!ok(s)) return s;
  do {
    s = step(total_);
  } while (s == Status::kBusy);
  return s;
}

Status DmpEncoder::install(CartesianDmp& active) const noexcept {
  if (stage_ != Stage::kDone) return Status::kNotReady;
  const Status s = validate_dmp(result_);
  if (!ok(s)) return s;
  active = result_;
  return Status::kOk;
}

}  // namespace coop
