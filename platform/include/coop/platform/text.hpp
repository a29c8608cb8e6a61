// A fixed-capacity text line and number formatting without stdio or the heap (newlib's printf may
// allocate; the board images link none of it). Truncates at the capacity, never overflows.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "coop/platform/console.h"

namespace coop::platform {

template <std::size_t Capacity = 256>
class Text {
 public:
  Text& operator<<(const char* s) noexcept {
    while (s && *s) put(*s++);
    return *this;
  }
  Text& operator<<(char c) noexcept {
    put(c);
    return *this;
  }
  // Every fundamental integer type once (the fixed-width aliases differ between host and board).
  Text& operator<<(int v) noexcept { return signed_decimal(v); }
  Text& operator<<(long v) noexcept { return signed_decimal(v); }
  Text& operator<<(long long v) noexcept { return signed_decimal(v); }
  Text& operator<<(unsigned v) noexcept { return unsigned_decimal(v); }
  Text& operator<<(unsigned long v) noexcept { return unsigned_decimal(v); }
  Text& operator<<(unsigned long long v) noexcept { return unsigned_decimal(v); }
  /// Doubles in scientific notation with 3 significant digits (e.g. 2.22e-16).
  Text& operator<<(double v) noexcept { return scientific(v, 3); }

  Text& hex(std::uint32_t v) noexcept {
    *this << "0x";
    for (int shift = 28; shift >= 0; shift -= 4) put("0123456789abcdef"[(v >> shift) & 0xFu]);
    return *this;
  }

  Text& scientific(double v, int digits) noexcept {
    if (std::isnan(v)) return *this << "nan";
    if (v < 0 || (v == 0 && std::signbit(v))) {
      put('-');
      v = -v;
    }
    if (std::isinf(v)) return *this << "inf";
    if (digits < 1) digits = 1;
    if (digits > 15) digits = 15;
    int exponent = 0;
    std::uint64_t mantissa = 0;  // `digits` significant digits
    const std::uint64_t limit = pow10(digits);
    if (v != 0) {
      exponent = static_cast<int>(std::floor(std::log10(v)));
      mantissa = static_cast<std::uint64_t>(std::llround(v / std::pow(10.0, exponent - digits + 1)));
      if (mantissa >= limit) {
        mantissa /= 10;
        ++exponent;
      } else if (mantissa < limit / 10) {
        mantissa *= 10;
        --exponent;
      }
    }
    char digits_text[20];
    int n = 0;
    for (int i = 0; i < digits; ++i) {
      digits_text[n++] = static_cast<char>('0' + mantissa % 10);
      mantissa /= 10;
    }
    put(digits_text[--n]);
    if (n > 0) put('.');
    while (n > 0) put(digits_text[--n]);
    put('e');
    if (exponent < 0) {
      put('-');
      exponent = -exponent;
    } else {
      put('+');
    }
    if (exponent < 10) put('0');
    return unsigned_decimal(static_cast<std::uint64_t>(exponent));
  }

  /// Fixed-point with `decimals` digits after the point (|v| < 1.8e19).
  Text& fixed(double v, int decimals) noexcept {
    if (std::isnan(v)) return *this << "nan";
    if (v < 0) {
      put('-');
      v = -v;
    }
    if (std::isinf(v) || v >= 1.8e19) return *this << "inf";
    const std::uint64_t scale = pow10(decimals);
    const std::uint64_t scaled = static_cast<std::uint64_t>(std::llround(v * static_cast<double>(scale)));
    unsigned_decimal(scaled / scale);
    if (decimals > 0) {
      put('.');
      std::uint64_t frac = scaled % scale;
      for (std::uint64_t d = scale / 10; d > 0; d /= 10) {
        put(static_cast<char>('0' + (frac / d) % 10));
      }
    }
    return *this;
  }

  [[nodiscard]] const char* c_str() const noexcept { return buffer_; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  void clear() noexcept {
    size_ = 0;
    buffer_[0] = '\0';
  }
  /// Write to the console and clear.
  void flush() noexcept {
    coop_platform_write(buffer_);
    clear();
  }

 private:
  static std::uint64_t pow10(int n) noexcept {
    std::uint64_t p = 1;
    for (int i = 0; i < n; ++i) p *= 10;
    return p;
  }
  void put(char c) noexcept {
    if (size_ + 1 < Capacity) {
      buffer_[size_++] = c;
      buffer_[size_] = '\0';
    }
  }
  Text& unsigned_decimal(unsigned long long v) noexcept {
    char digits[21];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (n > 0) put(digits[--n]);
    return *this;
  }
  Text& signed_decimal(long long v) noexcept {
    if (v < 0) {
      put('-');
      return unsigned_decimal(static_cast<unsigned long long>(-(v + 1)) + 1u);
    }
    return unsigned_decimal(static_cast<unsigned long long>(v));
  }

  char buffer_[Capacity] = {};
  std::size_t size_ = 0;
};

}  // namespace coop::platform
