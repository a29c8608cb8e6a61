#include <CppUTest/TestHarness.h>

#include <cstring>

#include "coop/status.hpp"

using namespace coop;

TEST_GROUP(Status){};

TEST(Status, EveryCodeHasADistinctText) {
  const int n = int(Status::kCount);
  for (int i = 0; i < n; ++i) {
    const char* a = to_string(Status(i));
    CHECK(a != nullptr);
    CHECK(std::strcmp(a, "unknown status") != 0);
    for (int j = 0; j < i; ++j) CHECK(std::strcmp(a, to_string(Status(j))) != 0);
  }
  STRCMP_EQUAL("ok", to_string(Status::kOk));
  CHECK(ok(Status::kOk));
  CHECK_FALSE(ok(Status::kNonFinite));
}
