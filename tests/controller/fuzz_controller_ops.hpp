// The byte format of the controller fuzzer's inputs (fuzz_controller.cpp), shared with the program that
// writes its seed corpus (make_fuzz_corpus.cpp).
//
// byte 0: where the input starts (byte % kStartCount, Start) and, for kStartFresh, the parameter variant
// (byte >> 2, kVariant* bits); then operations, each an opcode byte (taken modulo kOpCount) and its argument
// bytes. A read past the end gives 0, so every byte string is a valid input.
#pragma once

#include <cstdint>

namespace coop::fuzz {

/// The state an input starts in. The checkpoints are made once, by checked runs on the plant with the
/// base parameters (fuzz_controller.cpp).
enum Start : std::uint8_t {
  kStartFresh = 0,      ///< init(): Idle, no tick yet (the parameter variant applies)
  kStartReady,          ///< Ready with the valid skill at the home pose
  kStartDemonstrating,  ///< 0.3 s into a guided demonstration, no skill yet
  kStartCooperating,    ///< the valid skill's repetition with 98 % of its phase grid sampled
  kStartCount
};

/// Bits of byte 0 >> 2 for kStartFresh: the controller's parameters for this input.
enum : std::uint8_t {
  kVariantForceMode = 1u << 0,         ///< ControlParams::mode = kForce (default: kAcceleration)
  kVariantNoSpeedAdaptation = 1u << 1, ///< adapt_speed = false
  kVariantOrientationVariance = 1u << 2,  ///< track_orientation_variance = true
  kVariantNoJointLimits = 1u << 3,     ///< joint_limits.gain = 0
  /// the lead bound on (1.5 / 3 cm) with its person-force gate, and the arms report external joint torques
  /// (zero unless a tick perturbs them: kOpTick target 3)
  kVariantLeadBound = 1u << 4,
};

/// Byte 0 of an input: a start, and a parameter variant for kStartFresh.
constexpr std::uint8_t first_byte(Start start, std::uint8_t variant = 0) {
  return std::uint8_t(start | (variant << 2));
}

enum Op : std::uint8_t {
  /// One tick with a perturbed measurement. Args: links (bits 0-1 arm 1, 2-3 arm 2: ArmLink), kind
  /// (Perturbation), joint mask (2 bytes, bits 0-13), target (0: q, 1: qd, 2: both, 3: the external joint torques,
  /// which are optional: a non-finite one is not a fault), magnitude byte.
  /// The plant then steps with the tick's torque.
  kOpTick = 0,
  /// N control periods on the plant with both arms commanding. Args: count byte (N = 1 + byte % 16, times 8
  /// when flags bit 0), flags (bit 1: no background unit before each tick, bit 2: a person guides the
  /// object), guide offset (3 bytes: x, y, z in 1 mm steps, signed).
  kOpRun,
  /// background_step(max_samples, work). Arg: max_samples selector (kBackgroundSizes).
  kOpBackground,
  kOpStartDemonstration,
  kOpStopDemonstration,
  kOpStartRepetition,
  kOpStartReturn,
  kOpAbort,
  kOpClearFault,
  /// reset_to_skill(the valid skill).
  kOpResetValid,
  /// load_skill(the next L input bytes) and, when it loads, reset_to_skill. Args: L (2 bytes, LE), bytes.
  kOpResetFromBytes,
  /// The valid skill's blob with bytes flipped, loaded, and reset_to_skill when it loads. Args: count
  /// (1 + byte % 4), per flip: offset (2 bytes, LE, modulo the blob size) and xor mask; then flags (bit 0:
  /// recompute the CRC, so the payload reaches the loader's validation).
  kOpResetFlipped,
  /// reset_to_skill(the valid skill with fields changed, no blob). Args: count (1 + byte % 4), per change:
  /// field index (2 bytes, LE, modulo the number of doubles in a skill + 1; the last index is repetitions)
  /// and value kind (Value); then flags (bit 0: rebuild both DMPs' bases from their alpha_x after the
  /// changes).
  kOpResetMutated,
  /// The active skill saved, loaded back and given to reset_to_skill.
  kOpResetRoundTrip,
  kOpCount
};

/// How a perturbed tick changes the chosen joints' values.
enum Perturbation : std::uint8_t {
  kPerturbNone = 0,
  kPerturbNaN,
  kPerturbPlusInf,
  kPerturbMinusInf,
  kPerturbHuge,       ///< +-1e30 (sign from the magnitude byte's bit 7)
  kPerturbOverflow,   ///< +-1e300: finite, overflows in products
  kPerturbJump,       ///< += (magnitude - 128) * 0.01 (rad or rad/s)
  kPerturbFrozen,     ///< the previous tick's value
  kPerturbSign,       ///< negated
  kPerturbTiny,       ///< a subnormal number
  kPerturbCount
};

/// Value kinds of kOpResetMutated (for repetitions: zero, minus one = 0xFFFFFFFF, huge = 0x7FFFFFFF, ulp = + 1;
/// the others keep it).
enum Value : std::uint8_t {
  kValueNaN = 0,
  kValuePlusInf,
  kValueMinusInf,
  kValueHuge,        ///< 1e30
  kValueMinusHuge,   ///< -1e30
  kValueZero,
  kValueMinusOne,
  kValueNegated,
  kValueTiny,        ///< 1e-300
  kValueUlp,         ///< the next double above
  kValuePlusTenth,   ///< += 0.1
  kValueDouble,      ///< *= 2
  kValueCount
};

/// kOpBackground's selector (byte % kBackgroundSizeCount) -> max_samples.
inline constexpr unsigned long long kBackgroundSizes[] = {0, 1, 2, 7, 20, 100, 1000, 1000000, ~0ull};
inline constexpr unsigned kBackgroundSizeCount = sizeof kBackgroundSizes / sizeof kBackgroundSizes[0];

}  // namespace coop::fuzz
