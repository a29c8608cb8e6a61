// Strict command-line parsing: every malformed value is refused with a message naming the option.
#include <CppUTest/TestHarness.h>

#include <cstdint>
#include <string>
#include <vector>

#include "coop/tools/cli.hpp"

using namespace coop::tools::cli;

namespace {

/// argv for Args from a list of words (argv[0] = "prog").
struct Argv {
  std::vector<std::string> words;
  std::vector<char*> ptrs;
  explicit Argv(std::initializer_list<const char*> w) {
    words.emplace_back("prog");
    for (const char* s : w) words.emplace_back(s);
    for (std::string& s : words) ptrs.push_back(&s[0]);
  }
  int argc() const { return int(ptrs.size()); }
  char** argv() { return ptrs.data(); }
};

}  // namespace

TEST_GROUP(Cli){};

TEST(Cli, UnsignedTakesOnlyWholeDigitStringsInRange) {
  std::uint64_t v = 7;
  CHECK(parse_unsigned("0", 0, 10, v) && v == 0);
  CHECK(parse_unsigned("10", 0, 10, v) && v == 10);
  CHECK(parse_unsigned("18446744073709551615", 0, UINT64_MAX, v) && v == UINT64_MAX);
  v = 7;
  for (const char* bad : {"-1", "+1", "8x", " 3", "3 ", "", "0x10", "1e3", "3.0", "11", "18446744073709551616"}) {
    CHECK_FALSE_TEXT(parse_unsigned(bad, 0, 10, v), bad);
  }
  CHECK_FALSE(parse_unsigned("18446744073709551616", 0, UINT64_MAX, v));  // overflow
  CHECK_EQUAL(7u, v);  // nothing written on failure
  CHECK_FALSE(parse_unsigned(nullptr, 0, 10, v));
}

TEST(Cli, SignedAndRealAreStrictToo) {
  std::int64_t i = 0;
  CHECK(parse_signed("-5", -10, 10, i) && i == -5);
  CHECK(parse_signed("+5", -10, 10, i) && i == 5);
  CHECK_FALSE(parse_signed("-", -10, 10, i));
  CHECK_FALSE(parse_signed("--5", -10, 10, i));
  CHECK_FALSE(parse_signed("-11", -10, 10, i));
  CHECK_FALSE(parse_signed("5.", -10, 10, i));
  double d = 0;
  CHECK(parse_real("-0.10", -1, 1, d));
  DOUBLES_EQUAL(-0.1, d, 0);
  CHECK(parse_real("5e-1", 0, 1, d));
  DOUBLES_EQUAL(0.5, d, 0);
  d = 3;
  for (const char* bad : {"10cm", "0.5 ", " 0.5", "", ".", "nan", "inf", "0x1p3", "1e999", "2", "-1.5", "1..0"})
    CHECK_FALSE_TEXT(parse_real(bad, -1, 1, d), bad);
  DOUBLES_EQUAL(3, d, 0);
}

TEST(Cli, ArgsNamesTheOptionAndWhatItAccepts) {
  Argv a{"--seed", "-1"};
  Args args("coop-sim", a.argc(), a.argv());
  CHECK(args.more());
  STRCMP_EQUAL("--seed", args.option());
  std::uint64_t seed = 0;
  CHECK_FALSE(args.unsigned_value(seed, 0, UINT64_MAX));
  STRCMP_EQUAL("coop-sim: --seed: '-1' is not an integer in [0, 18446744073709551615]", args.error().c_str());

  Argv b{"--scenario"};
  Args missing("coop-sim", b.argc(), b.argv());
  (void)missing.option();
  const char* text = nullptr;
  CHECK_FALSE(missing.text_value(text));
  STRCMP_EQUAL("coop-sim: --scenario needs a value", missing.error().c_str());

  Argv c{"--delay", "0.25:4", "--delay", "0.5", "--burst", "100:7", "--burst", "100", "--delay", "0.5:0"};
  Args pairs("fri-robot-sim", c.argc(), c.argv());
  double rate = 0;
  std::uint64_t n = 0, m = 0;
  (void)pairs.option();
  CHECK(pairs.real_and_count(rate, 0, 1, n, 1, 1000, 3));
  DOUBLES_EQUAL(0.25, rate, 0);
  CHECK_EQUAL(4u, n);
  (void)pairs.option();
  CHECK(pairs.real_and_count(rate, 0, 1, n, 1, 1000, 3));
  CHECK_EQUAL(3u, n);  // the default count
  (void)pairs.option();
  CHECK(pairs.count_and_count(n, 0, UINT64_MAX, m, 0, 100));
  CHECK(n == 100 && m == 7);
  (void)pairs.option();
  CHECK_FALSE(pairs.count_and_count(n, 0, UINT64_MAX, m, 0, 100));  // the count is required
  (void)pairs.option();
  CHECK_FALSE(pairs.real_and_count(rate, 0, 1, n, 1, 1000, 3));  // 0 cycles is out of range
  CHECK(pairs.error().find("--delay") != std::string::npos);
  CHECK_FALSE(pairs.more());
}
