#include "coop/adapt/skill_store.hpp"

#include <cmath>
#include <cstring>

#include "coop/adapt/crc32.hpp"

namespace coop {

namespace {

class Writer {
 public:
  explicit Writer(std::uint8_t* out) : out_(out) {}
  void u8(std::uint8_t v) { out_[n_++] = v; }
  void u16(std::uint16_t v) {
    u8(std::uint8_t(v & 0xFFu));
    u8(std::uint8_t(v >> 8));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(std::uint8_t((v >> (8 * i)) & 0xFFu));
  }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 8; ++i) u8(std::uint8_t((bits >> (8 * i)) & 0xFFu));
  }
  std::size_t size() const { return n_; }

 private:
  std::uint8_t* out_;
  std::size_t n_ = 0;
};

class Reader {
 public:
  explicit Reader(const std::uint8_t* in) : in_(in) {}
  std::uint8_t u8() { return in_[n_++]; }
  std::uint16_t u16() {
    const std::uint16_t lo = u8();
    return std::uint16_t(lo | (std::uint16_t(u8()) << 8));
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(u8()) << (8 * i);
    return v;
  }
  double f64() {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= std::uint64_t(u8()) << (8 * i);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) finite_ = false;
    return v;
  }
  bool finite() const { return finite_; }

 private:
  const std::uint8_t* in_;
  std::size_t n_ = 0;
  bool finite_ = true;
};

template <typename M>
void write_matrix(Writer& w, const M& m) {
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) w.f64(m(r, c));
}
template <typename M>
void read_matrix(Reader& r, M& m) {
  for (int i = 0; i < m.rows(); ++i)
    for (int c = 0; c < m.cols(); ++c) m(i, c) = r.f64();
}

void write_dmp(Writer& w, const CartesianDmp& d) {
  w.f64(d.gains.alpha_z);
  w.f64(d.gains.beta_z);
  w.f64(d.gains.alpha_x);
  w.f64(d.tau);
  write_matrix(w, d.p0);
  write_matrix(w, d.g_p);
  for (const Quat& q : {d.q0, d.g_o}) {
    w.f64(q.w());
    w.f64(q.x());
    w.f64(q.y());
    w.f64(q.z());
  }
  write_matrix(w, d.w_p);
  write_matrix(w, d.w_o);
  write_matrix(w, d.v);
}

void read_dmp(Reader& r, CartesianDmp& d) {
  d.gains.alpha_z = r.f64();
  d.gains.beta_z = r.f64();
  d.gains.alpha_x = r.f64();
  d.tau = r.f64();
  read_matrix(r, d.p0);
  read_matrix(r, d.g_p);
  for (Quat* q : {&d.q0, &d.g_o}) {
    const double qw = r.f64(), qx = r.f64(), qy = r.f64(), qz = r.f64();
    *q = Quat(qw, qx, qy, qz);
  }
  read_matrix(r, d.w_p);
  read_matrix(r, d.w_o);
  read_matrix(r, d.v);
}

bool finite(const CartesianDmp& d) {
  return d.w_p.allFinite() && d.w_o.allFinite() && d.v.allFinite() && d.p0.allFinite() && d.g_p.allFinite() &&
         d.q0.coeffs().allFinite() && d.g_o.coeffs().allFinite() && std::isfinite(d.tau) &&
         std::isfinite(d.gains.alpha_z) && std::isfinite(d.gains.beta_z) && std::isfinite(d.gains.alpha_x);
}

}  // namespace

Status save_skill(const Skill& s, std::uint8_t* out, std::size_t capacity, std::size_t& written) noexcept {
  constexpr std::size_t size = skill_blob_size();
  if (out == nullptr || capacity < size) return Status::kCapacityExceeded;
  if (!finite(s.absolute) || !finite(s.relative) || !s.position_covariance.weights.allFinite() ||
      !s.orientation_covariance.weights.allFinite()) {
    return Status::kNonFinite;
  }
  Writer w(out);
  w.u8('C');
  w.u8('O');
  w.u8('O');
  w.u8('P');
  w.u16(kSkillBlobVersion);
  w.u16(std::uint16_t(kDmpShapeKernels));
  w.u16(std::uint16_t(kDmpSpeedKernels));
  w.u16(std::uint16_t(config::kCovarianceKernels));
  w.u32(std::uint32_t(size - 24));
  w.u32(s.repetitions);
  write_dmp(w, s.absolute);
  write_dmp(w, s.relative);
  write_matrix(w, s.position_covariance.weights);
  write_matrix(w, s.orientation_covariance.weights);
  w.u32(crc32(out, w.size()));
  written = w.size();
  return (written == size) ? Status::kOk : Status::kBadSize;
}

Status load_skill(const std::uint8_t* blob, std::size_t size, Skill& skill) noexcept {
  constexpr std::size_t expected = skill_blob_size();
  if (blob == nullptr || size < 24) return Status::kBadSize;
  if (blob[0] != 'C' || blob[1] != 'O' || blob[2] != 'O' || blob[3] != 'P') return Status::kBadMagic;
  Reader r(blob + 4);
  const std::uint16_t version = r.u16();
  if (version != kSkillBlobVersion) return Status::kBadVersion;
  const std::uint16_t n = r.u16(), m = r.u16(), k = r.u16();
  const std::uint32_t payload = r.u32();
  if (size != expected || payload != expected - 24) return Status::kBadSize;
  const std::uint32_t stored_crc = Reader(blob + size - 4).u32();
  if (crc32(blob, size - 4) != stored_crc) return Status::kBadCrc;
  if (n != kDmpShapeKernels || m != kDmpSpeedKernels || k != config::kCovarianceKernels) {
    return Status::kInvalidArgument;
  }
  Skill s;  // parsed into a copy: the caller's skill changes only on success
  s.repetitions = r.u32();
  read_dmp(r, s.absolute);
  read_dmp(r, s.relative);
  read_matrix(r, s.position_covariance.weights);
  read_matrix(r, s.orientation_covariance.weights);
  if (!r.finite()) return Status::kNonFinite;
  for (CartesianDmp* d : {&s.absolute, &s.relative}) {
    d->shape_basis = DmpShapeBasis::make(d->gains.alpha_x);
    d->speed_basis = DmpSpeedBasis::make(d->gains.alpha_x);
    const Status v = validate_dmp(*d);
    if (!ok(v)) return v;
  }
  skill = s;
  return Status::kOk;
}

}  // namespace coop
