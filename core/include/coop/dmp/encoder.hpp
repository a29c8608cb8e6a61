// Encoding of an SS-DMP from data, in bounded slices (paper section II and IV):
//  - from a demonstration (1): time stamps, positions, quaternions (optionally their derivatives);
//  - from phase-indexed samples on the fixed phase grid (the adaptation's (30)-(32), (38)), including a
//    least-squares fit of the speed weights v_j of (10) to the sampled nu.
// Forcing-term targets are accumulated sample by sample into N x N normal equations (and M x M for nu):
// no sample matrix is stored. step(K) processes at most K samples, so encoding can be spread over control
// ticks; the result lives in the encoder (a separate skill buffer) and replaces an active DMP only through
// install(), which refuses unless the fit finished and the result passed validate_dmp().
//
// Typical use (one slice per tick):
//   static DmpEncoder enc;  enc.begin(buffer, gains);             // kOk: started
//   each tick: Status s = enc.step(config::kEncodeSamplesPerSlice); // kBusy ... kOk (done) or an error
//   at a boundary: if (enc.done()) (void)enc.install(active_skill);
#pragma once

#include <Eigen/Cholesky>

#include <cstddef>
#include <cstdint>

#include "coop/dmp/cartesian_dmp.hpp"
#include "coop/dmp/demonstration.hpp"

namespace coop {

class DmpEncoder {
 public:
  enum class Stage : std::uint8_t {
    kIdle,          ///< nothing started (or cancelled)
    kAccumulating,  ///< reading samples, accumulating normal equations
    kSolving,       ///< all samples in; the next step() solves (its own slice)
    kDone,          ///< result() valid, install() allowed
    kFailed         ///< bad input or singular fit; error() says why
  };

  /// Start encoding a demonstration: tau = t_last - t_first, goal = last sample, start = first sample,
  /// v_j = 0. Checks what can be checked up front: kTooFewSamples (fewer than N samples),
  /// kCapacityExceeded (an overflowed DemoBuffer), kNonFinite, kBadQuaternion, kZeroDuration
  /// (t_last == t_first), kNonIncreasingTime (t_last < t_first), kInvalidArgument (bad gains).
  /// The rest (every sample) is checked while accumulating. The source must outlive the encoding.
  [[nodiscard]] Status begin(const DemoSource& demo, const DmpGains& gains = DmpGains{}) noexcept;

  /// Start encoding phase-indexed samples (grid of source.size() points, x_0 = 1 ... x_last = exp(-alpha_x))
  /// with time constant tau; fits w_p, w_o from the path and v_j from the sampled nu (nu > 0, else
  /// kInvalidArgument). Needs at least max(N, M) samples.
  [[nodiscard]] Status begin(const PhaseSource& samples, Scalar tau, const DmpGains& gains = DmpGains{}) noexcept;

  /// Do at most max_samples samples of work (or the final solve, as a slice of its own).
  /// kBusy: call again. kOk: done, result() valid. Any other code: failed (also kept in error());
  /// kNotReady if nothing was started. max_samples = 0 does nothing and returns kBusy while running.
  [[nodiscard]] Status step(std::size_t max_samples) noexcept;

  /// begin() + step() until finished: the one-shot encoding.
  [[nodiscard]] Status encode(const DemoSource& demo, const DmpGains& gains = DmpGains{}) noexcept;
  [[nodiscard]] Status encode(const PhaseSource& samples, Scalar tau, const DmpGains& gains = DmpGains{}) noexcept;

  /// Copy the finished result into `active` (kNotReady unless done; validate_dmp() is re-checked).
  /// On any error `active` is untouched. The caller restarts its DmpState (dmp_start) at the boundary.
  [[nodiscard]] Status install(CartesianDmp& active) const noexcept;

  /// Abandon the encoding in progress (the result is discarded).
  void cancel() noexcept { stage_ = Stage::kIdle; }

  [[nodiscard]] Stage stage() const noexcept { return stage_; }
  [[nodiscard]] bool done() const noexcept { return stage_ == Stage::kDone; }
  [[nodiscard]] bool busy() const noexcept { return stage_ == Stage::kAccumulating || stage_ == Stage::kSolving; }
  [[nodiscard]] Status error() const noexcept { return error_; }
  /// Progress: samples accumulated so far, out of samples_total(); the solve counts as one more unit.
  [[nodiscard]] std::size_t samples_done() const noexcept { return emitted_; }
  [[nodiscard]] std::size_t samples_total() const noexcept { return total_; }
  /// The finished skill (meaningful only when done()).
  [[nodiscard]] const CartesianDmp& result() const noexcept { return result_; }

  /// Relative ridge added to the diagonal of the normal equations: lambda = kRidge * trace(A) / N.
  static constexpr Scalar kRidge = 1e-10;

 private:
  struct Node {
    Scalar s = 0;  ///< abscissa: time since the first sample, or nominal time k tau / (B - 1)
    Scalar x = 1;  ///< phase
    Vec3 p = Vec3::Zero();
    Quat q = Quat::Identity();  ///< unit, on the previous node's hemisphere
    Scalar nu = 1;
    bool has_derivatives = false;
    Vec3 v = Vec3::Zero(), a = Vec3::Zero(), omega = Vec3::Zero(), omega_dot = Vec3::Zero();
  };
  using NormalMatrix = Eigen::Matrix<Scalar, int(kDmpShapeKernels), int(kDmpShapeKernels)>;
  using SpeedMatrix = Eigen::Matrix<Scalar, int(kDmpSpeedKernels), int(kDmpSpeedKernels)>;
  using ShapeVector = Eigen::Matrix<Scalar, int(kDmpShapeKernels), 1>;

  Status start_common(const DmpGains& gains, std::size_t count, std::size_t min_count) noexcept;
  Status read_node(std::size_t k, Node& node) noexcept;
  Status ensure_read(std::size_t k) noexcept;
  void accumulate(std::size_t i) noexcept;
  Status solve() noexcept;
  Status fail(Status s) noexcept {
    stage_ = Stage::kFailed;
    error_ = s;
    return s;
  }
  const Node& node(std::size_t k) const noexcept { return window_[k % 3]; }

  const DemoSource* demo_ = nullptr;
  const PhaseSource* phase_ = nullptr;
  Stage stage_ = Stage::kIdle;
  Status error_ = Status::kNotReady;
  std::size_t total_ = 0;
  std::size_t read_ = 0;     ///< samples read into the window
  std::size_t emitted_ = 0;  ///< samples accumulated
  Scalar t_first_ = 0;
  Scalar ds_ = 0;  ///< phase mode: nominal time between grid points

  CartesianDmp result_;  ///< the separate skill buffer (gains, tau, goal, start filled at begin)
  Eigen::LLT<NormalMatrix> llt_;     ///< solve()'s factor, kept here rather than on the board's small stack
  Eigen::LLT<SpeedMatrix> llt_nu_;
  Node window_[3];
  NormalMatrix A_ = NormalMatrix::Zero();
  DmpShapeWeights b_p_ = DmpShapeWeights::Zero();
  DmpShapeWeights b_o_ = DmpShapeWeights::Zero();
  SpeedMatrix A_nu_ = SpeedMatrix::Zero();
  DmpSpeedWeights b_nu_ = DmpSpeedWeights::Zero();
  Scalar nu_seen_min_ = 1;  ///< range of the sampled nu (phase mode): the fitted weights are kept inside it
  Scalar nu_seen_max_ = 1;
};

}  // namespace coop
