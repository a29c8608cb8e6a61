// Uses the installed FRI and POSIX components: the UDP transport bound on loopback, the FRI robot port
// over it (constructed, not run: there is no KRC), a command datagram encoded and decoded, and a few
// cycles of the POSIX pacer.
#include <cstdint>
#include <cstdio>

#include "coop/hal/fri/fri_codec.hpp"
#include "coop/hal/fri/fri_robot_port.hpp"
#include "coop/hal/fri/posix/fri_udp_transport.hpp"
#include "coop/hal/posix/periodic_pacer.hpp"
#include "coop/hal/robot_port.hpp"

namespace fri = coop::hal::fri;

int main() {
  fri::FriUdpConfig udp;
  for (auto& arm : udp.arm) {
    arm.local_address = "127.0.0.1";
    arm.local_port = 0;  // any free port
  }
  fri::FriUdpTransport transport;
  if (!coop::ok(transport.open(udp))) {
    std::printf("coop FRI consumer: cannot open the UDP transport on loopback\n");
    return 1;
  }
  fri::FriRobotPort port(transport, fri::FriPortConfig{});

  fri::FriCommand command;
  command.head.send_seq_count = 7;
  command.cmd.add_jnt_trq[3] = 1.5f;
  std::uint8_t datagram[fri::kCommandSize];
  std::size_t written = 0;
  fri::FriCommand decoded;
  const bool codec_ok = coop::ok(fri::encode_command(command, datagram, sizeof datagram, written)) &&
                        written == fri::kCommandSize &&
                        coop::ok(fri::decode_command(datagram, written, decoded)) &&
                        decoded.head.send_seq_count == 7 && decoded.cmd.add_jnt_trq[3] == 1.5f;

  coop::hal::PeriodicPacer pacer;
  const bool pacer_started = pacer.start(1'000'000);  // 1 ms
  for (int i = 0; pacer_started && i < 3; ++i) pacer.wait_next_cycle();

  const unsigned port0 = transport.local_port(0), port1 = transport.local_port(1);
  std::printf("coop FRI consumer: ports %u/%u, phase %s, arm %s, command %zu bytes, %llu paced cycles\n",
              port0, port1,
              fri::to_string(port.phase()), coop::hal::to_string(coop::hal::ArmStatus::kOffline), written,
              static_cast<unsigned long long>(pacer.stats().cycles));
  transport.close();
  const bool ok = codec_ok && port.phase() == fri::FriPortPhase::kWaitMonitor && pacer.stats().cycles == 3 &&
                  port0 != 0 && port1 != 0;
  return ok ? 0 : 1;
}
