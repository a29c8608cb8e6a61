// The updates after a repetition, eq. (30)-(32) and (31) for the covariance, in bounded slices
// (Algorithm 1, lines 11-13). For every grid point k of the phase grid, from the sampler's bin mean:
//   Delta p       = p_a,m(x_k) - p_a,l(x_k)                         (taken before the update)
//   p_a,l+1(x_k)  = p_a,l(x_k) + zeta Delta p                        (30)
//   Sigma_l+1(x_k)= (1 - zeta) Sigma_l(x_k) + zeta Delta p Delta p^T (31)
//     (beyond the paper, selectable: zeta_sigma in place of zeta here, and (1 - zeta) Delta p)
//   omega         = 2 log(q_a,m(x_k) * conj(q_a,l(x_k)))             (32), read as in docs/math.md
//   q_a,l+1(x_k)  = exp(zeta omega / 2) * q_a,l(x_k)                 (32)
//   nu_l+1(x_k)   = the nu used at that phase, (38)
// Optionally (off by default; beyond the paper) the orientation covariance
//   Sigma_o,l+1(x_k) = (1 - zeta) Sigma_o,l(x_k) + zeta omega omega^T.
// The updated covariances are fitted to RBF weights on the fixed grid (covariance.hpp). The trajectory samples are
// left on the grid for the SS-DMP phase-sample encoder.
#pragma once

#include <array>
#include <cstddef>

#include "coop/adapt/covariance.hpp"
#include "coop/adapt/phase_samples.hpp"
#include "coop/config.hpp"
#include "coop/dmp/demonstration.hpp"
#include "coop/math/types.hpp"
#include "coop/status.hpp"

namespace coop {

/// A trajectory sampled on the fixed phase grid x_k (k = 0 at x = 1).
struct GridTrajectory {
  static constexpr std::size_t kBins = config::kPhaseBins;
  std::array<Vec3, kBins> p;
  std::array<Quat, kBins> q;
  std::array<Scalar, kBins> nu;
};

/// A GridTrajectory read as phase samples (the SS-DMP encoder's input for the re-encoding, line 13).
class GridPhaseSource final : public PhaseSource {
 public:
  const GridTrajectory* grid = nullptr;
  [[nodiscard]] std::size_t size() const noexcept override { return GridTrajectory::kBins; }
  void sample(std::size_t k, PhaseSample& out) const noexcept override {
    out.p = grid->p[k];
    out.q = grid->q[k];
    out.nu = grid->nu[k];
  }
};

using CovarianceFit = FixedGridFit<config::kCovarianceKernels, config::kPhaseBins, 6>;

class RepetitionUpdate {
 public:
  /// Start an update from a complete repetition. zeta must be in [0, 1] (kInvalidArgument otherwise) and the
  /// sampler complete (kNotReady otherwise). Nothing the caller owns is changed before finish().
  [[nodiscard]] Status begin(const PhaseSampler& sampler, const CovarianceModel& position_covariance,
                             const CovarianceModel& orientation_covariance, Scalar zeta,
                             bool track_orientation_variance) noexcept;
  /// The same with the covariance's own forgetting factor zeta_sigma in (31) (in [0, 1]) and, with
  /// about_updated_mean, (1 - zeta) Delta p in place of Delta p there (docs/adaptation.md, beyond the paper).
  [[nodiscard]] Status begin(const PhaseSampler& sampler, const CovarianceModel& position_covariance,
                             const CovarianceModel& orientation_covariance, Scalar zeta,
                             bool track_orientation_variance, Scalar zeta_sigma, bool about_updated_mean) noexcept;

  /// Beyond the paper (docs/adaptation.md "The goal from where the plate settled"): after begin, before the
  /// first step: the measured positions of the path's end are taken as moved by w(s_k) delta_p_m, with
  /// w = smooth((s_k - s_from) / (1 - s_from)) for nominal time s_k = k / (B - 1) >= s_from (0 before), so
  /// the last grid point's measured position moves by delta_p_m exactly. kInvalidArgument (nothing set) for a
  /// non-finite delta or s_from outside [0, 1); kWrongState before begin.
  [[nodiscard]] Status shift_measured_end(const Vec3& delta_p_m, Scalar s_from) noexcept;

  /// Process at most max_bins grid points. `done` turns true after the last one.
  [[nodiscard]] Status step(const PhaseTable& table, std::size_t max_bins, bool& done) noexcept;

  /// Solve the covariance fits (bounded). Results are in trajectory() and the two models passed here.
  [[nodiscard]] Status finish(const CovarianceFit& fit, CovarianceModel& position_covariance,
                              CovarianceModel& orientation_covariance) noexcept;

  [[nodiscard]] const GridTrajectory& trajectory() const noexcept { return next_; }
  [[nodiscard]] std::size_t progress() const noexcept { return next_bin_; }
  /// Largest |Delta p| seen [m] (diagnostics).
  [[nodiscard]] Scalar max_deviation() const noexcept { return max_dp_; }

 private:
  const PhaseSampler* sampler_ = nullptr;
  CovarianceModel cov_p_{}, cov_o_{};
  Scalar zeta_ = 0;
  Scalar zeta_sigma_ = 0;
  Scalar spread_scale_ = 1;  ///< Delta p's factor in (31): 1, or 1 - zeta about the updated mean
  Vec3 end_shift_ = Vec3::Zero();  ///< shift_measured_end: delta_p_m and its ramp's start in nominal time
  Scalar end_shift_from_s_ = 1;
  bool track_o_ = false;
  std::size_t next_bin_ = 0;
  bool active_ = false;
  Scalar max_dp_ = 0;
  GridTrajectory next_{};
  CovarianceFit::Weights rhs_p_ = CovarianceFit::Weights::Zero();  // sum phi y^T of the fits
  CovarianceFit::Weights rhs_o_ = CovarianceFit::Weights::Zero();
};

}  // namespace coop
