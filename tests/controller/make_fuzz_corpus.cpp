// Writes the controller fuzzer's seed corpus (tests/controller/corpus/controller): inputs of realistic runs in
// the byte format of fuzz_controller_ops.hpp: a demonstration guided by a person and encoded, repetitions of
// the valid skill and a return, faults (non-finite measurements, a stopped arm, an arm that stops applying the
// torque, clear_fault), perturbed measurements, and the skill paths (mutated fields, flipped blob bytes, a
// blob from input bytes). Run by tools/fuzz-controller when the folder is empty.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "coop/adapt/crc32.hpp"
#include "coop/adapt/skill_store.hpp"
#include "fuzz_controller_ops.hpp"

using namespace coop;
using namespace coop::fuzz;

namespace {

constexpr std::uint8_t kCommanding = 0, kMonitoring = 1, kStale = 2, kStopped = 3;

struct Seed {
  std::vector<std::uint8_t> b;
  explicit Seed(std::uint8_t first) { b.push_back(first); }
  Seed& op(Op o) {
    b.push_back(o);
    return *this;
  }
  /// n control periods on the plant (rounded down to what the format can say), optionally guided toward
  /// the home pose + offset [mm].
  Seed& run(int n, bool background = true, bool guided = false, int ox = 0, int oy = 0, int oz = 0) {
    while (n > 0) {
      std::uint8_t flags = std::uint8_t((background ? 0 : 2) | (guided ? 4 : 0));
      int count;
      if (n >= 8) {
        count = n / 8 > 16 ? 16 : n / 8;
        flags |= 1;
        n -= 8 * count;
      } else {
        count = n;
        n = 0;
      }
      b.insert(b.end(), {kOpRun, std::uint8_t(count - 1), flags, std::uint8_t(std::int8_t(ox)),
                         std::uint8_t(std::int8_t(oy)), std::uint8_t(std::int8_t(oz))});
    }
    return *this;
  }
  Seed& tick(std::uint8_t arm1, std::uint8_t arm2, Perturbation kind = kPerturbNone, std::uint16_t mask = 0,
             std::uint8_t target = 0, std::uint8_t magnitude = 0) {
    b.insert(b.end(), {kOpTick, std::uint8_t(arm1 | (arm2 << 2)), kind, std::uint8_t(mask & 0xFF),
                       std::uint8_t(mask >> 8), target, magnitude});
    return *this;
  }
  Seed& background(std::uint8_t selector) {
    b.insert(b.end(), {kOpBackground, selector});
    return *this;
  }
  Seed& mutated(std::uint16_t field, Value value, bool rebuild_bases = false) {
    b.insert(b.end(), {kOpResetMutated, 0, std::uint8_t(field & 0xFF), std::uint8_t(field >> 8), value,
                       std::uint8_t(rebuild_bases ? 1 : 0)});
    return *this;
  }
  Seed& flipped(std::uint16_t offset, std::uint8_t mask, bool fix_crc) {
    b.insert(b.end(), {kOpResetFlipped, 0, std::uint8_t(offset & 0xFF), std::uint8_t(offset >> 8), mask,
                       std::uint8_t(fix_crc ? 1 : 0)});
    return *this;
  }
  Seed& from_bytes(const std::vector<std::uint8_t>& bytes) {
    b.insert(b.end(), {kOpResetFromBytes, std::uint8_t(bytes.size() & 0xFF), std::uint8_t(bytes.size() >> 8)});
    b.insert(b.end(), bytes.begin(), bytes.end());
    return *this;
  }
};

bool write(const std::string& dir, const std::string& name, const Seed& s) {
  const std::string path = dir + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool done = std::fwrite(s.b.data(), 1, s.b.size(), f) == s.b.size();
  return std::fclose(f) == 0 && done;
}

/// A blob with a valid header and CRC whose payload is all zero: it reaches the loader's validation.
std::vector<std::uint8_t> zero_payload_blob() {
  std::vector<std::uint8_t> blob(skill_blob_size(), 0);
  const char magic[] = "COOP";
  for (int i = 0; i < 4; ++i) blob[std::size_t(i)] = std::uint8_t(magic[i]);
  const auto u16 = [&](std::size_t at, std::uint16_t v) {
    blob[at] = std::uint8_t(v & 0xFF);
    blob[at + 1] = std::uint8_t(v >> 8);
  };
  const auto u32 = [&](std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) blob[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
  };
  u16(4, kSkillBlobVersion);
  u16(6, std::uint16_t(kDmpShapeKernels));
  u16(8, std::uint16_t(kDmpSpeedKernels));
  u16(10, std::uint16_t(config::kCovarianceKernels));
  u32(12, std::uint32_t(blob.size() - 24));
  u32(blob.size() - 4, crc32(blob.data(), blob.size() - 4));
  return blob;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const std::string dir = argv[1];
  bool written = true;

  const std::uint8_t fresh = first_byte(kStartFresh), ready = first_byte(kStartReady),
                     demonstrating = first_byte(kStartDemonstrating), cooperating = first_byte(kStartCooperating);

  // The demonstration checkpoint finished (a person guides 3 cm to the side), encoded by the background in
  // big units, and a return to its start.
  Seed demo(demonstrating);
  demo.run(8, true, true, 0, -30, 0).op(kOpStopDemonstration).background(7).background(7).run(2);
  demo.op(kOpStartReturn).run(52);
  written = written && write(dir, "demonstration", demo);

  // A demonstration too short to encode (kTooFewSamples: back to Idle), one aborted; the demonstration
  // checkpoint encoded on the simulation's schedule and its first repetition started.
  Seed short_demo(fresh);
  short_demo.run(1).op(kOpStartDemonstration).run(30, true, true, 20, 0, 0).op(kOpStopDemonstration).run(5);
  short_demo.op(kOpStartDemonstration).run(20).op(kOpAbort).run(2);
  written = written && write(dir, "demonstration_short", short_demo);
  Seed encoded(demonstrating);
  encoded.op(kOpStopDemonstration).run(8).op(kOpStartRepetition).run(56, false);
  written = written && write(dir, "demonstration_encoded", encoded);

  // A repetition in the force mode with the orientation variance tracked.
  Seed force(first_byte(kStartFresh, kVariantForceMode | kVariantOrientationVariance));
  force.run(1).op(kOpResetValid).op(kOpStartRepetition).run(60);
  written = written && write(dir, "force_mode_repetition", force);

  // A repetition with the lead bound and its person-force gate (force mode): external joint torques that
  // pull back hard, huge, non-finite, then none.
  Seed lead(first_byte(kStartFresh, kVariantForceMode | kVariantLeadBound));
  lead.run(1).op(kOpResetValid).op(kOpStartRepetition).run(8);
  for (int i = 0; i < 6; ++i) lead.tick(kCommanding, kCommanding, kPerturbJump, 0x3FFF, 3, 255);
  lead.tick(kCommanding, kCommanding, kPerturbHuge, 0x0081, 3, 0x80).tick(kCommanding, kCommanding, kPerturbNaN, 0x2000, 3);
  lead.tick(kCommanding, kCommanding, kPerturbPlusInf, 0x0001, 3).run(50);
  written = written && write(dir, "lead_bound_repetition", lead);

  // The end of a repetition: Adapting, the update learned on the simulation's schedule (Ready,
  // repetitions 2); the same learned in big units, then a return.
  Seed end(cooperating);
  end.run(64);
  written = written && write(dir, "repetition_end", end);
  Seed end_return(cooperating);
  end_return.run(12).background(7).background(7).run(4).op(kOpStartReturn).run(48);
  written = written && write(dir, "repetition_end_return", end_return);

  // The end of a repetition with the background in units of every size and paused.
  Seed units(cooperating);
  units.run(8, false).background(1).background(0).background(2).run(8, false).background(3).background(4);
  units.run(8, false).background(5).background(6).run(32);
  written = written && write(dir, "repetition_end_units", units);

  // Interrupted ends of a repetition: an abort while Adapting, an arm in monitor mode, a stopped arm, a
  // non-finite measurement while the update runs.
  Seed interrupted(cooperating);
  interrupted.run(16).op(kOpAbort).run(2).op(kOpStartRepetition).run(10).tick(kMonitoring, kCommanding);
  interrupted.run(2).op(kOpStartRepetition).run(10).tick(kCommanding, kStopped).op(kOpClearFault);
  interrupted.tick(kCommanding, kCommanding).op(kOpClearFault).run(10);
  written = written && write(dir, "repetition_interrupted", interrupted);
  Seed adapting_fault(cooperating);
  adapting_fault.run(16).tick(kCommanding, kCommanding, kPerturbNaN, 0x0001, 1).op(kOpClearFault).run(20);
  adapting_fault.op(kOpStartRepetition).run(20);
  written = written && write(dir, "adapting_fault", adapting_fault);

  // Repetitions of the valid skill from Ready: aborted and returned, pushed by the person.
  Seed rep(ready);
  rep.op(kOpStartRepetition).run(10).op(kOpAbort).op(kOpStartReturn).run(52);
  written = written && write(dir, "repetition", rep);
  Seed pushed(ready);
  pushed.op(kOpStartRepetition).run(64, true, true, 0, -60, 20);
  written = written && write(dir, "repetition_pushed", pushed);

  // Faults: a NaN joint while cooperating, clear_fault, a stopped arm (clear_fault waits for it), an arm in
  // monitor mode ending a repetition, stale arms, and abort in every state that has it.
  Seed faults(first_byte(kStartFresh, kVariantNoSpeedAdaptation));
  faults.run(1).op(kOpResetValid).op(kOpStartRepetition).run(5);
  faults.tick(kCommanding, kCommanding, kPerturbNaN, 1u << 3, 0).tick(kCommanding, kCommanding);
  faults.op(kOpClearFault).run(3).tick(kCommanding, kStopped).op(kOpClearFault).tick(kCommanding, kStopped);
  faults.tick(kCommanding, kCommanding).op(kOpClearFault).run(3).op(kOpStartRepetition).run(3);
  faults.tick(kMonitoring, kCommanding).op(kOpStartRepetition).run(2).op(kOpStartRepetition).run(3);
  faults.tick(kStale, kCommanding).tick(kStale, kStale).run(2).op(kOpAbort).op(kOpAbort);
  faults.op(kOpStartDemonstration).run(3).op(kOpAbort).op(kOpStartDemonstration).run(3).op(kOpStopDemonstration);
  faults.op(kOpAbort).op(kOpStartRepetition).run(3).op(kOpAbort).background(0).background(8);
  faults.tick(kStopped, kStopped, kPerturbPlusInf, 0x3FFF, 1).op(kOpClearFault).tick(kCommanding, kCommanding);
  faults.op(kOpClearFault).op(kOpStartReturn).run(3).op(kOpAbort);
  written = written && write(dir, "faults", faults);

  // Perturbed measurements while holding and while cooperating.
  Seed perturbed(ready);
  perturbed.run(3).tick(kCommanding, kCommanding, kPerturbHuge, 0x0001, 0, 0).op(kOpClearFault).run(3);
  perturbed.tick(kCommanding, kCommanding, kPerturbOverflow, 0x0080, 1, 0x80).op(kOpClearFault).run(3);
  perturbed.tick(kCommanding, kCommanding, kPerturbJump, 0x0102, 0, 200).run(3);
  perturbed.tick(kCommanding, kCommanding, kPerturbSign, 0x3FFF, 1).run(3);
  perturbed.tick(kCommanding, kCommanding, kPerturbFrozen, 0x3FFF, 2).run(3);
  perturbed.tick(kCommanding, kCommanding, kPerturbTiny, 0x2000, 2).run(3);
  perturbed.op(kOpStartRepetition).run(10).tick(kCommanding, kCommanding, kPerturbJump, 0x0010, 1, 20).run(10);
  perturbed.tick(kCommanding, kCommanding, kPerturbMinusInf, 0x0400, 1).op(kOpClearFault).run(3);
  written = written && write(dir, "perturbed", perturbed);

  // The skill paths: mutated fields (a NaN, a negative tau, a moved goal, another alpha_x with its bases),
  // flipped blob bytes with and without the CRC fixed, a header-valid blob of zeros, the round trip.
  Seed skills(fresh);
  skills.run(1).mutated(0, kValueNaN).mutated(3, kValueMinusOne).mutated(7, kValuePlusTenth);
  skills.mutated(2, kValueDouble, true).run(10).op(kOpStartRepetition).run(40).op(kOpAbort);
  skills.flipped(100, 0x01, false).flipped(100, 0x01, true).flipped(16, 0x02, true).flipped(4, 0x01, true);
  skills.from_bytes({'C', 'O', 'O', 'P', 1, 0}).from_bytes(zero_payload_blob());
  skills.op(kOpResetRoundTrip).op(kOpResetValid).op(kOpResetRoundTrip).run(10);
  written = written && write(dir, "skills", skills);

  // Every API call before the first tick and in Idle.
  Seed calls(fresh);
  for (std::uint8_t o = kOpStartDemonstration; o <= kOpResetRoundTrip; ++o) calls.op(Op(o));
  calls.run(1);
  for (std::uint8_t o = kOpStartDemonstration; o <= kOpResetRoundTrip; ++o) calls.op(Op(o));
  written = written && write(dir, "calls", calls);

  return written ? 0 : 1;
}
