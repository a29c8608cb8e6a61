#include "check.hpp"

#include <cmath>

namespace coop::selftest {

int Group::s_checks = 0;
int Group::s_failures = 0;
int Group::s_groups_failed = 0;

void Group::fail(const char* what, const double* err) noexcept {
  ++failures_;
  if (failures_ <= 3) {
    platform::Text<256> line;
    line << "    failed: " << name_ << ": " << what;
    if (err) line << " (error " << *err << ")";
    line << "\n";
    line.flush();
  }
}

void Group::finish() noexcept {
  if (finished_) return;
  finished_ = true;
  s_checks += checks_;
  s_failures += failures_;
  if (failures_ > 0) ++s_groups_failed;
  platform::Text<256> line;
  line << (failures_ == 0 ? "  PASS  " : "  FAIL  ") << name_ << ": " << checks_ << " checks";
  if (failures_ > 0) line << ", " << failures_ << " failed";
  if (tol_ > 0) line << ", worst error " << worst_ << " (tolerance " << tol_ << ")";
  line << "\n";
  line.flush();
}

double Rng::normal() noexcept {
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace coop::selftest
