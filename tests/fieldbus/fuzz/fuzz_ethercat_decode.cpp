// libFuzzer target: EtherCAT-style frame decoding with and without the Ethernet header, plus re-encoding
// of whatever decodes (must decode to the same frame). Built by tools/fuzz-fieldbus.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "coop/hal/ethercat/ethercat.hpp"

using namespace coop;
using namespace coop::hal::ethercat;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (bool eth : {false, true}) {
    Frame f;
    if (!ok(decode_frame(data, size, eth, f))) continue;
    std::uint8_t b[kEthernetFrameBytes];
    std::size_t n = 0;
    if (!ok(encode_frame(f, eth, b, sizeof b, n))) std::abort();
    Frame g;
    if (!ok(decode_frame(b, n, eth, g)) || g.index != f.index || g.wkc != f.wkc) std::abort();
    for (std::size_t i = 0; i < kDrives; ++i)
      if (g.in[i].position != f.in[i].position || g.out[i].controlword != f.out[i].controlword) std::abort();
  }
  return 0;
}
