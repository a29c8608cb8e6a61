// A learned skill in a file, so that it survives a restart: the skill store's blob (coop/adapt/skill_store.hpp,
// docs/adaptation.md "Skill store") written atomically and durably (coop/platform/posix/file_io.hpp) and read
// back through the store's checks. Host programs only (not on the control tick: a blob is 16 KiB of I/O).
#pragma once

#include "coop/adapt/skill_store.hpp"
#include "coop/platform/posix/file_io.hpp"
#include "coop/status.hpp"

namespace coop::hal::posix {

/// The file system's part and the skill store's verdict of one load or save.
struct SkillFileOutcome {
  coop::posix::FileResult file;  ///< error 0: the bytes were read / written (else errno and the failing step)
  Status skill = Status::kOk;    ///< load_skill / save_skill on the bytes (kBadCrc, kBadVersion, kBadSize, ...)
  [[nodiscard]] bool ok() const noexcept { return file.ok() && skill == Status::kOk; }
};

/// Read `path` and parse it into `skill`. On any failure (the file, or a blob the store refuses: corrupt, of
/// another version or of other kernel counts) `skill` is unchanged and the outcome says why.
[[nodiscard]] SkillFileOutcome load_skill_file(const char* path, Skill& skill) noexcept;

/// Serialise `skill` and replace `path` with it atomically: on any failure the previous file is intact.
[[nodiscard]] SkillFileOutcome save_skill_file(const char* path, const Skill& skill) noexcept;

}  // namespace coop::hal::posix
