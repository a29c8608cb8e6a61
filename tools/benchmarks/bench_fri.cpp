// FRI transport (docs/fri.md): codec time per cycle for both arms, and the unpaced loopback UDP round
// trip of a measurement and its answer. The paced 60 s latency distribution at 1 kHz is the separate
// program fri-latency (tools/fri-robot-sim), which runs the emulated KRC against the real port.
#include <benchmark/benchmark.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

#include "coop/hal/fri/fri_codec.hpp"

using namespace coop;
using namespace coop::hal::fri;

namespace {

FriMeasurement sample_measurement(std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  FriMeasurement m;
  m.intf.state = FriState::kCommand;
  m.intf.quality = FriQuality::kPerfect;
  m.intf.desired_msr_sample_time_s = 0.001f;
  for (float& x : m.data.msr_jnt_pos) x = u(g);
  for (float& x : m.data.jacobian) x = u(g);
  for (float& x : m.data.mass_matrix) x = u(g);
  for (float& x : m.data.gravity) x = u(g);
  return m;
}

// One cycle of the remote for both arms: decode two measurements, encode two commands.
void BM_FriCycleBothArms(benchmark::State& state) {
  std::uint8_t msr[2][kMeasurementSize];
  for (int a = 0; a < 2; ++a) {
    std::size_t n = 0;
    (void)encode_measurement(sample_measurement(std::uint64_t(a + 1)), msr[a], kMeasurementSize, n);
  }
  FriMeasurement m[2];
  FriCommand c[2];
  std::uint8_t out[2][kCommandSize];
  for (auto _ : state) {
    for (int a = 0; a < 2; ++a) {
      if (!ok(decode_measurement(msr[a], kMeasurementSize, m[a]))) state.SkipWithError("decode");
      c[a].head.refl_seq_count = m[a].head.send_seq_count;
      c[a].cmd.cmd_flags = cmd_flags::kJntPos | cmd_flags::kJntTrq | cmd_flags::kJntStiff | cmd_flags::kJntDamp;
      for (std::size_t j = 0; j < kJoints; ++j) {
        c[a].cmd.jnt_pos[j] = m[a].data.msr_jnt_pos[j];
        c[a].cmd.add_jnt_trq[j] = 1.0f - m[a].data.gravity[j];
      }
      std::size_t n = 0;
      if (!ok(encode_command(c[a], out[a], kCommandSize, n))) state.SkipWithError("encode");
    }
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FriCycleBothArms)->Name("fri/cycle_decode_encode_both_arms");

void BM_FriDecodeMeasurement(benchmark::State& state) {
  std::uint8_t msr[kMeasurementSize];
  std::size_t n = 0;
  (void)encode_measurement(sample_measurement(3), msr, sizeof msr, n);
  FriMeasurement m;
  for (auto _ : state) {
    benchmark::DoNotOptimize(decode_measurement(msr, sizeof msr, m));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FriDecodeMeasurement)->Name("fri/decode_measurement");

void BM_FriEncodeCommand(benchmark::State& state) {
  FriCommand c;
  std::uint8_t out[kCommandSize];
  std::size_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(encode_command(c, out, sizeof out, n));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FriEncodeCommand)->Name("fri/encode_command");

int udp_socket(sockaddr_in& addr) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  addr = sockaddr_in{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  (void)::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  (void)::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  timeval tv{0, 200000};
  (void)::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  return fd;
}

// Unpaced loopback round trip: 916-byte measurement out, the echo thread decodes it and answers with a
// 376-byte command, which is decoded here. Counters: median, p99 and max over the run [us].
void BM_FriLoopbackRoundTrip(benchmark::State& state) {
  sockaddr_in krc_addr{}, remote_addr{};
  const int krc = udp_socket(krc_addr);
  const int remote = udp_socket(remote_addr);
  std::atomic<bool> stop{false};
  std::thread echo([&] {
    std::uint8_t buf[2048];
    FriMeasurement m;
    FriCommand c;
    std::uint8_t out[kCommandSize];
    while (!stop.load()) {
      const ssize_t n = ::recv(remote, buf, sizeof buf, 0);
      if (n <= 0) continue;
      if (!ok(decode_measurement(buf, std::size_t(n), m))) continue;
      c.head.refl_seq_count = m.head.send_seq_count;
      std::size_t w = 0;
      (void)encode_command(c, out, sizeof out, w);
      (void)::sendto(remote, out, w, 0, reinterpret_cast<sockaddr*>(&krc_addr), sizeof krc_addr);
    }
  });
  std::uint8_t msr[kMeasurementSize];
  FriMeasurement m = sample_measurement(4);
  std::vector<double> us;
  us.reserve(1 << 16);
  std::uint8_t buf[2048];
  FriCommand c;
  std::uint16_t seq = 0;
  for (auto _ : state) {
    m.head.send_seq_count = seq++;
    std::size_t n = 0;
    (void)encode_measurement(m, msr, sizeof msr, n);
    const auto t0 = std::chrono::steady_clock::now();
    (void)::sendto(krc, msr, n, 0, reinterpret_cast<sockaddr*>(&remote_addr), sizeof remote_addr);
    ssize_t r = 0;
    for (int k = 0; k < 4; ++k) {  // skip stale answers (a timed-out earlier round)
      r = ::recv(krc, buf, sizeof buf, 0);
      if (r <= 0) break;
      if (ok(decode_command(buf, std::size_t(r), c)) && c.head.refl_seq_count == m.head.send_seq_count) break;
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (r > 0 && us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  stop = true;
  echo.join();
  ::close(krc);
  ::close(remote);
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
    state.counters["max_us"] = us.back();
  }
}
BENCHMARK(BM_FriLoopbackRoundTrip)->Name("fri/loopback_round_trip")->Iterations(20000)->UseRealTime();

}  // namespace
