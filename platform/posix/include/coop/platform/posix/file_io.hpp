// Whole-file reads and atomic replacement on a POSIX file system, for what must survive a restart or a power
// loss in the middle of a write (a learned skill, docs/adaptation.md "Skill store").
//
//   write_file_atomically(path, data, size): the bytes go to a temporary file in the same directory
//   (path + ".tmp"), which is flushed to the disk (fsync), renamed over `path` (rename(2) is atomic within a
//   file system: a reader sees the old or the new file, never a part), and the directory is flushed so that
//   the rename itself is durable. On any failure the temporary file is removed and `path` is as it was.
#pragma once

#include <cstddef>

namespace coop::posix {

/// What a file operation did: error 0 on success, else the errno of the failing step, named by `step`
/// ("open", "write", "fsync", "rename", "fsync directory", "read", "too large", ...).
struct FileResult {
  int error = 0;
  const char* step = "";
  [[nodiscard]] bool ok() const noexcept { return error == 0; }
};

/// Replace `path` by `size` bytes of `data`, atomically and durably (file comment). The temporary file is
/// created with mode 0600 (owner only) and keeps it.
[[nodiscard]] FileResult write_file_atomically(const char* path, const void* data, std::size_t size) noexcept;

/// Read all of `path` into `buffer` (`capacity` bytes); `size` is the file's size. A file larger than
/// `capacity` is refused (error EFBIG, step "too large") and nothing is read.
[[nodiscard]] FileResult read_file(const char* path, void* buffer, std::size_t capacity, std::size_t& size) noexcept;

}  // namespace coop::posix
