// The robot ports coop-sim runs its scenarios over (docs/experiment.md, "Transports"): in process
// (hal/sim's SimRobotPort), over FRI against the emulated KRC, and over the fieldbus transports against
// the simulated CiA 402 drives. The plant stays the run's one plant; the transports only change what
// stands between the controller and it. Every transport except "sim" runs stepped on simulated time:
// every byte crosses the kernel's sockets (loopback UDP, socketpairs) through the production codecs,
// links and ports, but the far side (KRC, drives) advances when the controller's side waits for it, so a
// run is deterministic and as fast as the computation allows. Host tool code (it may allocate).
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "coop/hal/robot_port.hpp"
#include "coop/hal/sim/plant.hpp"
#include "coop/hal/sim/scene.hpp"

namespace coop::experiment {

/// The names `--transport` takes.
inline constexpr const char* kTransportNames[] = {"sim", "fri", "can-fd", "can-classic", "ethercat-udp", "ethercat-raw"};
[[nodiscard]] bool is_transport_name(const std::string& name);

class Transport {
 public:
  virtual ~Transport() = default;
  [[nodiscard]] virtual hal::RobotPort& port() = 0;
  /// The transport's counters (transport.json).
  [[nodiscard]] virtual nlohmann::json stats() const = 0;
  /// Why the transport stopped commanding (safe state of its port, emulator failure), "" if it has not.
  [[nodiscard]] virtual std::string fault() const = 0;
};

/// Build `name`'s transport over `plant` (reset at the home pose already). `pacer`: real-time pacing, only
/// for "sim". nullptr and `error` set when it cannot be built here (e.g. AF_PACKET not permitted).
[[nodiscard]] std::unique_ptr<Transport> make_transport(const std::string& name, hal::sim::Plant& plant,
                                                        const hal::sim::SceneParams& scene, hal::CyclePacer* pacer,
                                                        std::string& error);

}  // namespace coop::experiment
