#include "coop/hal/robot_port.hpp"

namespace coop::hal {

const char* to_string(ArmStatus status) noexcept {
  switch (status) {
    case ArmStatus::kOffline: return "offline";
    case ArmStatus::kMonitoring: return "monitoring";
    case ArmStatus::kCommanding: return "commanding";
    case ArmStatus::kFault: return "fault";
  }
  return "unknown";
}

}  // namespace coop::hal
