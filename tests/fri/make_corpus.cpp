// Writes the fuzzer's seed corpus (tests/fri/corpus/measurement): valid measurements of every state and
// quality, and one of each malformed class. Run once by tools/fuzz when the folder is empty.
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "coop/hal/fri/fri_codec.hpp"
#include "fri_test_data.hpp"

using namespace coop;
using namespace coop::hal::fri;

static void write(const std::string& dir, const std::string& name, const std::uint8_t* b, std::size_t n) {
  const std::string path = dir + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return;
  std::fwrite(b, 1, n, f);
  std::fclose(f);
}

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const std::string dir = argv[1];
  std::mt19937_64 g(5);
  std::uint8_t b[1024];
  std::size_t n = 0;
  int k = 0;
  for (int state = -1; state <= 2; ++state)
    for (int quality = -1; quality <= 3; ++quality) {
      FriMeasurement m = coop::test::random_measurement(g);
      m.intf.state = FriState(state);
      m.intf.quality = FriQuality(quality);
      if (!ok(encode_measurement(m, b, sizeof b, n))) return 1;
      write(dir, "valid_" + std::to_string(k++), b, n);
    }
  FriMeasurement m = coop::test::random_measurement(g);
  (void)encode_measurement(m, b, sizeof b, n);
  write(dir, "truncated", b, 500);
  write(dir, "header_only", b, 8);
  b[6] = 0x05;
  b[7] = 0x10;
  write(dir, "bad_id", b, n);
  (void)encode_measurement(m, b, sizeof b, n);
  b[4] = 0;
  write(dir, "bad_length", b, n);
  (void)encode_measurement(m, b, sizeof b, n);
  std::memset(b + 888, 0xFF, 4);
  write(dir, "nan_gravity", b, n);
  (void)encode_measurement(m, b, sizeof b, n);
  b[144] = 9;
  write(dir, "bad_state", b, n);
  FriCommand c = coop::test::random_command(g);
  (void)encode_command(c, b, sizeof b, n);
  write(dir, "a_command", b, n);
  return 0;
}
