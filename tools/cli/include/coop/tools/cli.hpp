// Strict command-line parsing for the programs in tools/. Every value is taken whole: "8x", "10cm", "-1"
// for a count, "0.5" for an integer, " 3", "" and an option without its value are errors, each with a
// message that names the option and what it accepts.
//
//   coop::tools::cli::Args args("coop-sim", argc, argv);
//   while (args.more()) {
//     const std::string o = args.option();
//     if (o == "--seed") { if (!args.unsigned_value(seed, 0, UINT64_MAX)) return args.fail(); }
//     else return args.unknown();
//   }
#pragma once

#include <cstdint>
#include <string>

namespace coop::tools::cli {

/// The whole of `text` is a decimal integer without sign in [min, max].
[[nodiscard]] bool parse_unsigned(const char* text, std::uint64_t min, std::uint64_t max, std::uint64_t& out);
/// The whole of `text` is a decimal integer, optionally signed, in [min, max].
[[nodiscard]] bool parse_signed(const char* text, std::int64_t min, std::int64_t max, std::int64_t& out);
/// The whole of `text` is a finite decimal number (strtod's syntax, no hex, no inf/nan) in [min, max].
[[nodiscard]] bool parse_real(const char* text, double min, double max, double& out);

class Args {
 public:
  Args(const char* program, int argc, char** argv, int first = 1) : program_(program), argc_(argc), argv_(argv), i_(first) {}

  [[nodiscard]] bool more() const { return i_ < argc_; }
  /// The next argument, as the current option.
  const char* option();
  /// The current option's value (the next argument); false (and an error) when there is none.
  [[nodiscard]] bool text_value(const char*& out);
  template <class T>
  [[nodiscard]] bool unsigned_value(T& out, std::uint64_t min, std::uint64_t max) {
    std::uint64_t v = 0;
    if (!unsigned_value_(v, min, max)) return false;
    out = static_cast<T>(v);
    return true;
  }
  template <class T>
  [[nodiscard]] bool signed_value(T& out, std::int64_t min, std::int64_t max) {
    std::int64_t v = 0;
    if (!signed_value_(v, min, max)) return false;
    out = static_cast<T>(v);
    return true;
  }
  [[nodiscard]] bool real_value(double& out, double min, double max);
  /// "A:B" with A a real in [min_a, max_a] and B an unsigned integer in [min_b, max_b]; without ":B" B is
  /// `default_b`.
  [[nodiscard]] bool real_and_count(double& a, double min_a, double max_a, std::uint64_t& b, std::uint64_t min_b,
                                    std::uint64_t max_b, std::uint64_t default_b);

  /// "A:B" with A in [min_a, max_a] and B in [min_b, max_b], both unsigned integers, B required.
  [[nodiscard]] bool count_and_count(std::uint64_t& a, std::uint64_t min_a, std::uint64_t max_a, std::uint64_t& b,
                                     std::uint64_t min_b, std::uint64_t max_b);

  /// The error of the last failed call ("coop-sim: --seed: '-1' is not an integer in [0, ...]").
  [[nodiscard]] const std::string& error() const { return error_; }
  /// Print the error to stderr and return 2 (the exit code for a usage error).
  int fail() const;
  /// Report the current option as unknown and return 2.
  int unknown();

 private:
  bool unsigned_value_(std::uint64_t& out, std::uint64_t min, std::uint64_t max);
  bool signed_value_(std::int64_t& out, std::int64_t min, std::int64_t max);
  bool bad(const char* text, const std::string& what);

  const char* program_;
  int argc_;
  char** argv_;
  int i_;
  const char* current_ = "";
  std::string error_;
};

}  // namespace coop::tools::cli
