// A learned skill in a file (skill_file.hpp).
#include "coop/hal/posix/skill_file.hpp"

#include <array>
#include <cerrno>
#include <cstdint>

namespace coop::hal::posix {

SkillFileOutcome load_skill_file(const char* path, Skill& skill) noexcept {
  SkillFileOutcome outcome;
  std::array<std::uint8_t, config::kSkillBlobCapacity> blob{};
  std::size_t size = 0;
  outcome.file = coop::posix::read_file(path, blob.data(), blob.size(), size);
  if (!outcome.file.ok()) return outcome;
  outcome.skill = load_skill(blob.data(), size, skill);  // leaves `skill` unchanged on any error
  return outcome;
}

SkillFileOutcome save_skill_file(const char* path, const Skill& skill) noexcept {
  SkillFileOutcome outcome;
  std::array<std::uint8_t, config::kSkillBlobCapacity> blob{};
  std::size_t size = 0;
  outcome.skill = save_skill(skill, blob.data(), blob.size(), size);
  if (!ok(outcome.skill)) return outcome;  // nothing written: the previous file stays
  outcome.file = coop::posix::write_file_atomically(path, blob.data(), size);
  return outcome;
}

}  // namespace coop::hal::posix
