#include "coop/hal/ethercat/ethercat.hpp"

#include <cstring>

namespace coop::hal::ethercat {

using cia402::get_u16;
using cia402::get_u32;
using cia402::put_u16;
using cia402::put_u32;

Status encode_frame(const Frame& f, bool with_ethernet, std::uint8_t* bytes, std::size_t capacity,
                    std::size_t& written) noexcept {
  const std::size_t n = with_ethernet ? kEthernetFrameBytes : kUdpPayloadBytes;
  if (capacity < n) return Status::kCapacityExceeded;
  std::uint8_t* p = bytes;
  if (with_ethernet) {
    std::memcpy(p, f.destination.b, 6);
    std::memcpy(p + 6, f.source.b, 6);
    p[12] = std::uint8_t(kEtherType >> 8);  // EtherType is big-endian on the wire
    p[13] = std::uint8_t(kEtherType & 0xFFu);
    p += kEthernetHeaderBytes;
  }
  put_u16(p, std::uint16_t(kDatagramBytes | (1u << 12)));  // length, type 1
  p += kEcatHeaderBytes;
  p[0] = kCmdLrw;
  p[1] = f.index;
  put_u32(p + 2, kLogicalAddress);
  put_u16(p + 6, std::uint16_t(kImageBytes));  // no circulating / more-follows flags
  put_u16(p + 8, 0);
  std::uint8_t* data = p + kDatagramHeaderBytes;
  for (std::size_t i = 0; i < kDrives; ++i) cia402::pack(f.out[i], data + i * cia402::kRxPdoBytes);
  for (std::size_t i = 0; i < kDrives; ++i) cia402::pack(f.in[i], data + kOutputBytes + i * cia402::kTxPdoBytes);
  put_u16(data + kImageBytes, f.wkc);
  written = n;
  return Status::kOk;
}

Status decode_frame(const std::uint8_t* bytes, std::size_t size, bool with_ethernet, Frame& out) noexcept {
  if (bytes == nullptr) return Status::kInvalidArgument;
  const std::size_t header = with_ethernet ? kEthernetHeaderBytes : 0;
  // Ethernet pads short frames to 60 bytes; ours is longer, so a padded size is never expected: allow
  // trailing bytes only on the raw medium (FCS or padding a NIC may keep).
  if (size < header + kUdpPayloadBytes) return Status::kBadSize;
  if (!with_ethernet && size != kUdpPayloadBytes) return Status::kBadSize;
  Frame f;
  const std::uint8_t* p = bytes;
  if (with_ethernet) {
    if (((unsigned(p[12]) << 8) | p[13]) != kEtherType) return Status::kInvalidArgument;
    std::memcpy(f.destination.b, p, 6);
    std::memcpy(f.source.b, p + 6, 6);
    p += kEthernetHeaderBytes;
  }
  const std::uint16_t h = get_u16(p);
  if ((h >> 12) != 1u) return Status::kInvalidArgument;   // type: EtherCAT commands
  if ((h & 0x7FFu) != kDatagramBytes) return Status::kBadSize;
  p += kEcatHeaderBytes;
  if (p[0] != kCmdLrw) return Status::kInvalidArgument;
  f.index = p[1];
  if (get_u32(p + 2) != kLogicalAddress) return Status::kInvalidArgument;
  const std::uint16_t lf = get_u16(p + 6);
  if ((lf & 0x7FFu) != kImageBytes) return Status::kBadSize;
  if ((lf & 0xC000u) != 0) return Status::kInvalidArgument;  // more-follows or circulating
  const std::uint8_t* data = p + kDatagramHeaderBytes;
  for (std::size_t i = 0; i < kDrives; ++i) cia402::unpack(data + i * cia402::kRxPdoBytes, f.out[i]);
  for (std::size_t i = 0; i < kDrives; ++i) cia402::unpack(data + kOutputBytes + i * cia402::kTxPdoBytes, f.in[i]);
  f.wkc = get_u16(data + kImageBytes);
  out = f;
  return Status::kOk;
}

Status EthercatLink::start() noexcept {
  if (config_.clock == nullptr || config_.receive_timeout_ns < 0) return Status::kInvalidArgument;
  stats_ = EthercatStats{};
  std::size_t n = 0;
  for (int k = 0; k < 1024 && carrier_.receive(buffer_, sizeof buffer_, n, 0) != Status::kNotReady; ++k) {
  }
  return Status::kOk;
}

Status EthercatLink::receive_inputs(cia402::ProcessImage& image, cia402::LinkReport& report) noexcept {
  ++stats_.cycles;
  std::size_t n = 0;
  // Whatever is queued now answers an earlier cycle: late.
  for (int k = 0; k < 1024; ++k) {
    const Status s = carrier_.receive(buffer_, sizeof buffer_, n, 0);
    if (s == Status::kNotReady) break;
    if (s == Status::kWrongState) return s;
    ++stats_.late_frames;
  }
  // Send this cycle's frame: the outputs, the inputs area zero, WKC 0.
  index_ = std::uint8_t(index_ + 1u);
  frame_.index = index_;
  frame_.wkc = 0;
  frame_.source = config_.master_mac;
  for (auto& b : frame_.destination.b) b = 0xFF;
  for (std::size_t i = 0; i < kDrives; ++i) {
    frame_.out[i] = image.out[i];
    frame_.in[i] = cia402::TxPdo{};
  }
  const bool eth = carrier_.with_ethernet();
  Status s = encode_frame(frame_, eth, buffer_, sizeof buffer_, n);
  if (ok(s)) s = carrier_.send(buffer_, n);
  if (!ok(s)) return s;
  // Receive it back before the deadline.
  bool good = false;
  bool answered = false;
  const std::int64_t deadline = config_.clock->now_ns() + config_.receive_timeout_ns;
  for (int k = 0; k < 1024 && !answered; ++k) {
    const std::int64_t left = deadline - config_.clock->now_ns();
    s = carrier_.receive(buffer_, sizeof buffer_, n, left > 0 ? left : 0);
    if (s == Status::kNotReady) break;
    if (s == Status::kWrongState) return s;
    Frame got;
    if (!ok(decode_frame(buffer_, n, eth, got))) {
      ++stats_.malformed_frames;
      continue;
    }
    if (got.index != index_) {
      ++stats_.late_frames;
      continue;
    }
    answered = true;
    stats_.last_wkc = got.wkc;
    if (got.wkc != config_.expected_wkc) {
      ++stats_.wkc_mismatches;
      break;
    }
    for (std::size_t i = 0; i < kDrives; ++i) {
      image.in[i] = got.in[i];
      report.fresh[i] = true;
    }
    good = true;
  }
  if (!answered) ++stats_.lost_frames;
  if (good) {
    stats_.consecutive_bad = 0;
  } else {
    ++stats_.bad_cycles;
    if (++stats_.consecutive_bad > config_.max_bad_cycles) report.link_failed = true;
  }
  return Status::kOk;
}

Status EthercatLink::send_outputs(const cia402::ProcessImage&) noexcept {
  // The outputs travel with the next cycle's frame (SOEM's send/receive at the start of the cycle).
  return Status::kOk;
}

}  // namespace coop::hal::ethercat
