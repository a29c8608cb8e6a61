// EtherCAT-style cyclic exchange of the 14-drive process image (docs/fieldbus.md, "EtherCAT"):
//   Ethernet header (raw carrier only): destination MAC, source MAC, EtherType 0x88A4 (big-endian)
//   EtherCAT header, u16 LE: length of the datagrams (11 bits), reserved (1), type (4) = 1 (commands)
//   One LRW datagram: cmd 12, index (the cycle's frame counter), logical address u32 LE = 0,
//     length/flags u16 LE (11 bits length = 252, more-follows = 0), IRQ u16, data[252], working counter u16
//   Data: the outputs of drive 0..13 (RxPDO, 5 bytes each), then their inputs (TxPDO, 13 bytes each).
// LRW working-counter rule: a slave that takes its outputs from the frame adds 2, one that puts its inputs
// into it adds 1: expected working counter = 14 x 3 = 42 (outputs WKC x 2 + inputs WKC).
// Over UDP (port 34980) the payload is the EtherCAT header and datagram without the Ethernet header.
// EthercatLink: the cia402::ProcessDataLink (send the frame with the outputs, receive it back with a
// timeout, check index and WKC; a bad cycle leaves the inputs stale; more than max_bad_cycles consecutive
// bad cycles reports link_failed). Portable: no heap, no OS; carriers in socket_carriers.hpp (host).
#pragma once

#include <cstddef>
#include <cstdint>

#include "coop/hal/cia402/cia402_port.hpp"

namespace coop::hal::ethercat {

using cia402::kDrives;

inline constexpr std::uint16_t kEtherType = 0x88A4;
inline constexpr std::uint16_t kUdpPort = 34980;  ///< 0x88A4
inline constexpr std::uint8_t kCmdLrw = 12;
inline constexpr std::size_t kEthernetHeaderBytes = 14;
inline constexpr std::size_t kEcatHeaderBytes = 2;
inline constexpr std::size_t kDatagramHeaderBytes = 10;
inline constexpr std::size_t kOutputBytes = kDrives * cia402::kRxPdoBytes;  ///< 70
inline constexpr std::size_t kInputBytes = kDrives * cia402::kTxPdoBytes;   ///< 182
inline constexpr std::size_t kImageBytes = kOutputBytes + kInputBytes;     ///< 252
inline constexpr std::size_t kDatagramBytes = kDatagramHeaderBytes + kImageBytes + 2;
inline constexpr std::size_t kUdpPayloadBytes = kEcatHeaderBytes + kDatagramBytes;         ///< 266
inline constexpr std::size_t kEthernetFrameBytes = kEthernetHeaderBytes + kUdpPayloadBytes;  ///< 280
inline constexpr std::uint16_t kExpectedWkc = std::uint16_t(kDrives * 3);  ///< 42
inline constexpr std::uint32_t kLogicalAddress = 0;

struct Mac {
  std::uint8_t b[6] = {0x02, 0, 0, 0, 0, 0x01};
};

/// A decoded process-data frame.
struct Frame {
  std::uint8_t index = 0;
  std::uint16_t wkc = 0;
  Mac destination{};
  Mac source{};
  cia402::RxPdo out[kDrives];
  cia402::TxPdo in[kDrives];
};

/// Frame -> bytes: with_ethernet adds the 14-byte Ethernet header (raw carrier). kCapacityExceeded if
/// capacity is too small. written = kEthernetFrameBytes or kUdpPayloadBytes.
[[nodiscard]] Status encode_frame(const Frame& frame, bool with_ethernet, std::uint8_t* bytes, std::size_t capacity,
                                  std::size_t& written) noexcept;
/// Bytes -> frame. kBadSize for a size or length field that does not fit; kInvalidArgument for another
/// EtherType, EtherCAT type, command, address, a second datagram (more-follows), or a circulating frame.
/// frame untouched unless kOk.
[[nodiscard]] Status decode_frame(const std::uint8_t* bytes, std::size_t size, bool with_ethernet, Frame& frame) noexcept;

/// Raw EtherCAT frames on some medium. receive() waits up to timeout_ns: kOk (size set), kNotReady
/// (timeout), kWrongState (carrier error).
class EthercatCarrier {
 public:
  [[nodiscard]] virtual Status send(const std::uint8_t* bytes, std::size_t size) noexcept = 0;
  [[nodiscard]] virtual Status receive(std::uint8_t* bytes, std::size_t capacity, std::size_t& size,
                                       std::int64_t timeout_ns) noexcept = 0;
  /// True if frames carry the Ethernet header (raw), false for the UDP payload.
  [[nodiscard]] virtual bool with_ethernet() const noexcept = 0;
  /// A file descriptor to wait on with poll() (host carriers), or -1.
  [[nodiscard]] virtual int native_handle() const noexcept { return -1; }

 protected:
  EthercatCarrier() = default;
  ~EthercatCarrier() = default;
  EthercatCarrier(const EthercatCarrier&) = default;
  EthercatCarrier& operator=(const EthercatCarrier&) = default;
};

struct EthercatLinkConfig {
  std::int64_t receive_timeout_ns = 900'000;
  std::uint16_t expected_wkc = kExpectedWkc;
  std::uint32_t max_bad_cycles = 10;  ///< consecutive bad cycles tolerated; one more: link_failed
  Mac master_mac{};
  cia402::MonotonicClock* clock = nullptr;  ///< required
};

struct EthercatStats {
  std::uint64_t cycles = 0;
  std::uint64_t bad_cycles = 0;       ///< lost, WKC mismatch or malformed (total)
  std::uint32_t consecutive_bad = 0;
  std::uint64_t lost_frames = 0;      ///< no answer before the deadline
  std::uint64_t wkc_mismatches = 0;
  std::uint64_t late_frames = 0;      ///< answers of an earlier cycle (index), dropped
  std::uint64_t malformed_frames = 0;
  std::uint16_t last_wkc = 0;
};

class EthercatLink final : public cia402::ProcessDataLink {
 public:
  EthercatLink(EthercatCarrier& carrier, const EthercatLinkConfig& config) noexcept : carrier_(carrier), config_(config) {}

  [[nodiscard]] Status start() noexcept override;
  [[nodiscard]] Status receive_inputs(cia402::ProcessImage& image, cia402::LinkReport& report) noexcept override;
  [[nodiscard]] Status send_outputs(const cia402::ProcessImage& image) noexcept override;
  [[nodiscard]] const EthercatStats& stats() const noexcept { return stats_; }

 private:
  EthercatCarrier& carrier_;
  EthercatLinkConfig config_;
  EthercatStats stats_{};
  std::uint8_t index_ = 0;
  std::uint8_t buffer_[kEthernetFrameBytes + 64] = {};
  Frame frame_{};
};

}  // namespace coop::hal::ethercat
