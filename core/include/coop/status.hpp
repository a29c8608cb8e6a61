// Status codes returned by every fallible function of the core. No exceptions anywhere.
#pragma once

#include <cstdint>

namespace coop {

enum class [[nodiscard]] Status : std::uint8_t {
  kOk = 0,
  kInvalidArgument,      ///< a parameter is out of its documented range
  kNonFinite,            ///< NaN or Inf in an input
  kCapacityExceeded,     ///< more data than a static buffer holds
  kTooFewSamples,        ///< fewer samples than kernels to fit
  kNonIncreasingTime,    ///< time stamps not strictly increasing
  kBadQuaternion,        ///< quaternion norm off by more than the tolerance
  kZeroDuration,         ///< a demonstration or trajectory without duration
  kSingular,             ///< a matrix could not be factorised
  kIllConditioned,       ///< a factorisation succeeded only with damping
  kSaturated,            ///< output was clipped to a limit
  kWrongState,           ///< the call is not allowed in the current state
  kBusy,                 ///< work in progress; call again
  kNotReady,             ///< nothing to use yet
  kBadVersion,           ///< serialized data of another version
  kBadSize,              ///< serialized data of the wrong size
  kBadCrc,               ///< checksum mismatch
  kBadMagic,             ///< not a coop blob
  kFallback,             ///< the safe fallback torque was used
  kTruncated,            ///< a datagram or message shorter than its format
  kBadId,                ///< a datagram of another kind (id field)
  kBadLength,            ///< a length field disagrees with the data's size
  kOutOfRange,           ///< an enumerated or bounded field holds a value outside its range
  kArmStopped,           ///< the robot port reports an arm stopped (fault, brakes, lost link)
  kArmNotCommanding,     ///< an arm is measured but does not apply the commanded torque
  kCount                 ///< number of codes (not a status)
};

/// Short, stable text for a status code ("ok", "non-finite input", ...). Never null.
const char* to_string(Status status) noexcept;

[[nodiscard]] constexpr bool ok(Status status) noexcept { return status == Status::kOk; }

}  // namespace coop
