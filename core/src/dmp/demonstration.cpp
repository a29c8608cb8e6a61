#include "coop/dmp/demonstration.hpp"

#include <cmath>

#include "coop/math/quaternion.hpp"

namespace coop {

Status DemoBuffer::push(Scalar t, const Vec3& p, const Quat& q) noexcept {
  if (!std::isfinite(t) || !p.allFinite() || !all_finite(q)) return Status::kNonFinite;
  if (std::abs(q.norm() - Scalar(1)) > kDemoQuaternionNormTolerance) return Status::kBadQuaternion;
  if (size_ > 0 && !(t > t_[size_ - 1])) return Status::kNonIncreasingTime;
  if (size_ == kCapacity) {
    overflowed_ = true;
    return Status::kCapacityExceeded;
  }
  t_[size_] = t;
  p_[size_] = {float(p.x()), float(p.y()), float(p.z())};
  q_[size_] = {float(q.w()), float(q.x()), float(q.y()), float(q.z())};
  ++size_;
  return Status::kOk;
}

void DemoBuffer::sample(std::size_t k, DemoSample& out) const noexcept {
  if (k >= size_) k = size_ == 0 ? 0 : size_ - 1;
  out.t = t_[k];
  out.p = Vec3(Scalar(p_[k][0]), Scalar(p_[k][1]), Scalar(p_[k][2]));
  out.q = Quat(Scalar(q_[k][0]), Scalar(q_[k][1]), Scalar(q_[k][2]), Scalar(q_[k][3]));
  out.has_derivatives = false;
}

}  // namespace coop
