#include "coop/tools/cli.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace coop::tools::cli {
namespace {

bool all_digits(const char* s, std::size_t from) {
  if (s[from] == '\0') return false;
  for (const char* p = s + from; *p != '\0'; ++p)
    if (*p < '0' || *p > '9') return false;
  return true;
}

}  // namespace

bool parse_unsigned(const char* text, std::uint64_t min, std::uint64_t max, std::uint64_t& out) {
  if (text == nullptr || !all_digits(text, 0)) return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (errno == ERANGE || end == nullptr || *end != '\0') return false;
  if (v < min || v > max) return false;
  out = v;
  return true;
}

bool parse_signed(const char* text, std::int64_t min, std::int64_t max, std::int64_t& out) {
  if (text == nullptr) return false;
  const std::size_t digits_from = (text[0] == '-' || text[0] == '+') ? 1 : 0;
  if (!all_digits(text, digits_from)) return false;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text, &end, 10);
  if (errno == ERANGE || end == nullptr || *end != '\0') return false;
  if (v < min || v > max) return false;
  out = v;
  return true;
}

bool parse_real(const char* text, double min, double max, double& out) {
  if (text == nullptr || text[0] == '\0') return false;
  // strtod's decimal syntax only: digits, one sign, one point, an exponent (no blanks, hex, inf or nan).
  for (const char* p = text; *p != '\0'; ++p)
    if (std::strchr("0123456789+-.eE", *p) == nullptr) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (errno == ERANGE || end == text || *end != '\0' || !std::isfinite(v)) return false;
  if (!(v >= min && v <= max)) return false;
  out = v;
  return true;
}

const char* Args::option() {
  current_ = argv_[i_++];
  return current_;
}

bool Args::text_value(const char*& out) {
  if (i_ >= argc_) {
    error_ = std::string(program_) + ": " + current_ + " needs a value";
    return false;
  }
  out = argv_[i_++];
  return true;
}

bool Args::bad(const char* text, const std::string& what) {
  error_ = std::string(program_) + ": " + current_ + ": '" + text + "' is not " + what;
  return false;
}

bool Args::unsigned_value_(std::uint64_t& out, std::uint64_t min, std::uint64_t max) {
  const char* t = nullptr;
  if (!text_value(t)) return false;
  if (parse_unsigned(t, min, max, out)) return true;
  return bad(t, "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
}

bool Args::signed_value_(std::int64_t& out, std::int64_t min, std::int64_t max) {
  const char* t = nullptr;
  if (!text_value(t)) return false;
  if (parse_signed(t, min, max, out)) return true;
  return bad(t, "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
}

bool Args::real_value(double& out, double min, double max) {
  const char* t = nullptr;
  if (!text_value(t)) return false;
  if (parse_real(t, min, max, out)) return true;
  char range[96];
  std::snprintf(range, sizeof range, "a number in [%g, %g]", min, max);
  return bad(t, range);
}

bool Args::real_and_count(double& a, double min_a, double max_a, std::uint64_t& b, std::uint64_t min_b,
                          std::uint64_t max_b, std::uint64_t default_b) {
  const char* t = nullptr;
  if (!text_value(t)) return false;
  const std::string s(t);
  const std::size_t colon = s.find(':');
  const std::string first = s.substr(0, colon);
  char what[160];
  std::snprintf(what, sizeof what, "A[:B] with A a number in [%g, %g] and B an integer in [%llu, %llu]", min_a, max_a,
                static_cast<unsigned long long>(min_b), static_cast<unsigned long long>(max_b));
  if (!parse_real(first.c_str(), min_a, max_a, a)) return bad(t, what);
  if (colon == std::string::npos) {
    b = default_b;
    return true;
  }
  if (!parse_unsigned(s.c_str() + colon + 1, min_b, max_b, b)) return bad(t, what);
  return true;
}

bool Args::count_and_count(std::uint64_t& a, std::uint64_t min_a, std::uint64_t max_a, std::uint64_t& b,
                           std::uint64_t min_b, std::uint64_t max_b) {
  const char* t = nullptr;
  if (!text_value(t)) return false;
  const std::string s(t);
  const std::size_t colon = s.find(':');
  const std::string what = "A:B with A an integer in [" + std::to_string(min_a) + ", " + std::to_string(max_a) +
                           "] and B an integer in [" + std::to_string(min_b) + ", " + std::to_string(max_b) + "]";
  if (colon == std::string::npos) return bad(t, what);
  if (!parse_unsigned(s.substr(0, colon).c_str(), min_a, max_a, a)) return bad(t, what);
  if (!parse_unsigned(s.c_str() + colon + 1, min_b, max_b, b)) return bad(t, what);
  return true;
}

int Args::fail() const {
  std::fprintf(stderr, "%s\n", error_.c_str());
  return 2;
}

int Args::unknown() {
  error_ = std::string(program_) + ": unknown option " + current_ + " (--help)";
  return fail();
}

}  // namespace coop::tools::cli
