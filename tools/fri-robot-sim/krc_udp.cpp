// Real-time UDP driver of the emulated KRC (krc_udp.hpp).
#include "krc_udp.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "coop/hal/fri/posix/fri_udp_transport.hpp"

namespace coop::fri_sim {

bool request_realtime(int priority) noexcept {
  sched_param p{};
  p.sched_priority = priority;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) != 0) return false;
  (void)mlockall(MCL_CURRENT | MCL_FUTURE);
  return true;
}

void release_realtime() noexcept {
  sched_param p{};
  p.sched_priority = 0;
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
}

KrcUdpDriver::~KrcUdpDriver() { close(); }

void KrcUdpDriver::close() noexcept {
  for (int& fd : fd_) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
}

Status KrcUdpDriver::open(const KrcUdpConfig& config) noexcept {
  close();
  in_addr remote{};
  if (config.remote_address == nullptr || inet_pton(AF_INET, config.remote_address, &remote) != 1)
    return Status::kInvalidArgument;
  remote_ip_ = remote.s_addr;
  for (std::size_t a = 0; a < 2; ++a) {
    remote_port_[a] = htons(config.remote_port[a]);
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_port = htons(config.local_port[a]);
    if (inet_pton(AF_INET, config.local_address, &local.sin_addr) != 1) return Status::kInvalidArgument;
    fd_[a] = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_[a] < 0 || ::bind(fd_[a], reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
      close();
      return Status::kWrongState;
    }
    sockaddr_in bound{};
    socklen_t len = sizeof bound;
    (void)::getsockname(fd_[a], reinterpret_cast<sockaddr*>(&bound), &len);
    bound_[a] = ntohs(bound.sin_port);
  }
  return Status::kOk;
}

std::size_t KrcUdpDriver::take_commands(KrcEmulator& krc, double now_s, std::uint64_t timeout_ns) noexcept {
  if (fd_[0] < 0 || fd_[1] < 0) return 0;
  if (timeout_ns > 0) {
    pollfd fds[2] = {{fd_[0], POLLIN, 0}, {fd_[1], POLLIN, 0}};
    timespec ts{time_t(timeout_ns / 1000000000ull), long(timeout_ns % 1000000000ull)};
    (void)::ppoll(fds, 2, &ts, nullptr);
  }
  std::uint8_t buffer[2048];
  std::size_t taken = 0;
  for (std::size_t a = 0; a < 2; ++a) {
    for (int m = 0; m < 16; ++m) {
      const ssize_t n = ::recv(fd_[a], buffer, sizeof buffer, MSG_DONTWAIT | MSG_TRUNC);
      if (n < 0) break;
      krc.on_command(a, buffer, std::size_t(n) < sizeof buffer ? std::size_t(n) : sizeof buffer, now_s);
      ++taken;
    }
  }
  return taken;
}

void KrcUdpDriver::send_due(KrcEmulator& krc, std::size_t sent[2]) noexcept {
  std::uint8_t buffer[2048];
  std::size_t arm = 0, size = 0;
  while (krc.pop(arm, buffer, sizeof buffer, size)) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = remote_ip_;
    to.sin_port = remote_port_[arm];
    if (::sendto(fd_[arm], buffer, size, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to), sizeof to) ==
        ssize_t(size))
      ++sent[arm];
    else
      ++stats_.send_errors;
  }
}

Status KrcUdpDriver::run(KrcEmulator& krc, std::uint64_t cycles, const std::atomic<bool>* stop) noexcept {
  if (fd_[0] < 0 || fd_[1] < 0) return Status::kWrongState;
  const std::uint64_t period = std::uint64_t(krc.config().cycle_s * 1e9 + 0.5);
  const std::uint64_t t0 = hal::fri::monotonic_ns();
  std::uint64_t next = t0 + period;
  for (std::uint64_t k = 0; k < cycles; ++k) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) break;
    // until the deadline: take the commands as they arrive
    for (int guard = 0; guard < 10000; ++guard) {
      std::uint64_t now = hal::fri::monotonic_ns();
      (void)take_commands(krc, double(now - t0) * 1e-9, 0);
      now = hal::fri::monotonic_ns();
      if (now >= next) break;
      const std::uint64_t wait = next - now;
      pollfd fds[2] = {{fd_[0], POLLIN, 0}, {fd_[1], POLLIN, 0}};
      timespec ts{time_t(wait / 1000000000ull), long(wait % 1000000000ull)};
      (void)::ppoll(fds, 2, &ts, nullptr);
    }
    const std::uint64_t now = hal::fri::monotonic_ns();
    const double late = double(now - next) * 1e-9;
    if (late > stats_.max_tick_lateness_s) stats_.max_tick_lateness_s = late;
    const Status s = krc.tick(double(now - t0) * 1e-9);
    if (!ok(s)) return s;
    std::size_t sent[2] = {0, 0};
    send_due(krc, sent);
    ++stats_.cycles;
    next += period;
    if (now > next + period / 2) {  // fell behind (descheduled): skip, like the KRC's fixed clock
      ++stats_.overruns;
      next = now + period;
    }
  }
  return Status::kOk;
}

}  // namespace coop::fri_sim
