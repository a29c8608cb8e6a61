// Demonstration data of eq. (1) and the adaptation's phase-indexed samples, as read-only sample sources
// for the encoder, plus the static demonstration buffer recorded during kinesthetic guiding.
//
// The encoder reads samples one at a time through these interfaces and accumulates normal equations, so
// no sample matrix is ever stored: a source may be the recorded DemoBuffer, a log replayed from elsewhere,
// a 1 kHz stream of any length, or the adaptation's phase bins.
#pragma once

#include <array>
#include <cstddef>

#include "coop/config.hpp"
#include "coop/math/types.hpp"
#include "coop/status.hpp"

namespace coop {

/// Largest allowed deviation of a demonstrated quaternion's norm from 1.
inline constexpr Scalar kDemoQuaternionNormTolerance = 1e-3;

/// One sample of (1). If has_derivatives is false, v, a, omega, omega_dot are ignored and computed by the
/// encoder's 3-point differentiation (docs/dmp.md).
struct DemoSample {
  Scalar t = 0;               ///< time stamp [s], strictly increasing
  Vec3 p = Vec3::Zero();      ///< position [m]
  Quat q = Quat::Identity();  ///< orientation; norm within 1e-3 of 1 (normalised by the encoder)
  bool has_derivatives = false;
  Vec3 v = Vec3::Zero();          ///< velocity [m/s]
  Vec3 a = Vec3::Zero();          ///< acceleration [m/s^2]
  Vec3 omega = Vec3::Zero();      ///< angular velocity, base frame [rad/s]
  Vec3 omega_dot = Vec3::Zero();  ///< angular acceleration [rad/s^2]
};

/// Random-access, read-only source of demonstration samples. The encoder reads each index once, in order
/// (plus the first and the last once more at the start). Must outlive an encoding that uses it.
class DemoSource {
 public:
  [[nodiscard]] virtual std::size_t size() const noexcept = 0;
  virtual void sample(std::size_t k, DemoSample& out) const noexcept = 0;
  /// True when the source knows it lost samples (an overflowed DemoBuffer): the encoder refuses it.
  [[nodiscard]] virtual bool truncated() const noexcept { return false; }

 protected:
  DemoSource() = default;
  DemoSource(const DemoSource&) = default;
  DemoSource& operator=(const DemoSource&) = default;
  ~DemoSource() = default;
};

/// One phase-indexed sample: the pose the skill should pass through at grid phase x_k and the speed
/// scaling nu(x_k) wanted there.
struct PhaseSample {
  Vec3 p = Vec3::Zero();
  Quat q = Quat::Identity();
  Scalar nu = 1;  ///< > 0
};

/// Source of samples on the fixed phase grid x_k = phase_grid_point(k, size(), alpha_x), k = 0..size()-1
/// (x_0 = 1, x_last = exp(-alpha_x), uniform in nominal time). Same reading rules as DemoSource.
class PhaseSource {
 public:
  [[nodiscard]] virtual std::size_t size() const noexcept = 0;
  virtual void sample(std::size_t k, PhaseSample& out) const noexcept = 0;

 protected:
  PhaseSource() = default;
  PhaseSource(const PhaseSource&) = default;
  PhaseSource& operator=(const PhaseSource&) = default;
  ~PhaseSource() = default;
};

/// The demonstration buffer: config::kDemoCapacity samples of (t, p, q), meant to be a static object
/// (it is large: see bytes()). Time in double, position and quaternion in float (0.12 um at 1 m, 1e-7 rad;
/// docs/dmp.md). push() validates each sample; a rejected sample is not stored. Once a push was refused
/// for lack of room, the buffer is marked overflowed and the encoder refuses it (kCapacityExceeded) until
/// clear(): a truncated demonstration would otherwise be encoded with the wrong goal.
class DemoBuffer final : public DemoSource {
 public:
  static constexpr std::size_t kCapacity = config::kDemoCapacity;

  void clear() noexcept {
    size_ = 0;
    overflowed_ = false;
  }

  /// kNonFinite, kNonIncreasingTime (t <= previous t), kBadQuaternion (|q| - 1 > 1e-3),
  /// kCapacityExceeded (full; marks the buffer overflowed).
  [[nodiscard]] Status push(Scalar t, const Vec3& p, const Quat& q) noexcept;

  [[nodiscard]] std::size_t size() const noexcept override { return size_; }
  [[nodiscard]] bool overflowed() const noexcept { return overflowed_; }
  [[nodiscard]] bool truncated() const noexcept override { return overflowed_; }
  [[nodiscard]] bool full() const noexcept { return size_ == kCapacity; }
  void sample(std::size_t k, DemoSample& out) const noexcept override;

  /// Static memory of one buffer.
  [[nodiscard]] static constexpr std::size_t bytes() noexcept { return sizeof(DemoBuffer); }

 private:
  std::array<double, kCapacity> t_{};
  std::array<std::array<float, 3>, kCapacity> p_{};
  std::array<std::array<float, 4>, kCapacity> q_{};  // w, x, y, z
  std::size_t size_ = 0;
  bool overflowed_ = false;
};

}  // namespace coop
