#include "coop/status.hpp"

namespace coop {

const char* to_string(Status status) noexcept {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kNonFinite: return "non-finite input";
    case Status::kCapacityExceeded: return "capacity exceeded";
    case Status::kTooFewSamples: return "too few samples";
    case Status::kNonIncreasingTime: return "time stamps not increasing";
    case Status::kBadQuaternion: return "quaternion not unit";
    case Status::kZeroDuration: return "zero duration";
    case Status::kSingular: return "singular matrix";
    case Status::kIllConditioned: return "ill-conditioned, damped";
    case Status::kSaturated: return "saturated";
    case Status::kWrongState: return "not allowed in this state";
    case Status::kBusy: return "busy";
    case Status::kNotReady: return "not ready";
    case Status::kBadVersion: return "wrong version";
    case Status::kBadSize: return "wrong size";
    case Status::kBadCrc: return "bad checksum";
    case Status::kBadMagic: return "not a coop blob";
    case Status::kFallback: return "safe fallback";
    case Status::kTruncated: return "truncated";
    case Status::kBadId: return "wrong datagram id";
    case Status::kBadLength: return "length field mismatch";
    case Status::kOutOfRange: return "field out of range";
    case Status::kArmStopped: return "an arm stopped";
    case Status::kArmNotCommanding: return "an arm does not apply the torque";
    case Status::kCount: break;
  }
  return "unknown status";
}

}  // namespace coop
