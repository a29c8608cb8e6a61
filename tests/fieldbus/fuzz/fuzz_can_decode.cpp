// libFuzzer target: SocketCAN wire decoding and CANopen message decoding (both mappings) of arbitrary
// datagrams, plus re-encoding of whatever decodes. Built by tools/fuzz-fieldbus.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "coop/hal/can/canopen.hpp"

using namespace coop;
using namespace coop::hal::can;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CanFrame f;
  if (!ok(decode_wire(data, size, f))) return 0;
  if (f.len > (f.fd ? 64 : 8)) std::abort();
  std::uint8_t b[kFdWireBytes];
  std::size_t n = 0;
  if (ok(encode_wire(f, b, sizeof b, n))) {
    CanFrame g;
    if (!ok(decode_wire(b, n, g)) || g.id != f.id || g.len != f.len) std::abort();  // round trip
  }
  for (bool fd : {false, true}) {
    Message m;
    (void)decode_message(f, fd, m);
  }
  return 0;
}
