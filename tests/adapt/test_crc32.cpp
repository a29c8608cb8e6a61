#include <CppUTest/TestHarness.h>

#include <cstring>

#include "coop/adapt/crc32.hpp"

using namespace coop;

TEST_GROUP(Crc32){};

TEST(Crc32, KnownVectorsAndIncremental) {
  const char* s = "123456789";
  const auto* b = reinterpret_cast<const std::uint8_t*>(s);
  CHECK_EQUAL(0xCBF43926u, crc32(b, 9));
  CHECK_EQUAL(0u, crc32(b, 0));
  CHECK_EQUAL(crc32(b, 9), crc32(b + 4, 5, crc32(b, 4)));
  const char* fox = "The quick brown fox jumps over the lazy dog";
  CHECK_EQUAL(0x414FA339u, crc32(reinterpret_cast<const std::uint8_t*>(fox), std::strlen(fox)));
}
