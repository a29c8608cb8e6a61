// Whole-file reads and atomic, durable replacement (file_io.hpp).
#include "coop/platform/posix/file_io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace coop::posix {

namespace {

constexpr std::size_t kMaxPath = 4096;

FileResult failure(const char* step, int error) noexcept { return FileResult{error != 0 ? error : EIO, step}; }

/// write(2) until all is written or it fails (EINTR retried).
int write_all(int fd, const unsigned char* data, std::size_t size) noexcept {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data += n;
    size -= std::size_t(n);
  }
  return 0;
}

/// The directory part of `path` ("." for a bare name) into `out`.
bool directory_of(const char* path, char (&out)[kMaxPath]) noexcept {
  const char* slash = std::strrchr(path, '/');
  if (slash == nullptr) {
    std::snprintf(out, sizeof out, ".");
    return true;
  }
  const std::size_t n = slash == path ? 1 : std::size_t(slash - path);
  if (n >= sizeof out) return false;
  std::memcpy(out, path, n);
  out[n] = '\0';
  return true;
}

}  // namespace

FileResult write_file_atomically(const char* path, const void* data, std::size_t size) noexcept {
  if (path == nullptr || *path == '\0' || (data == nullptr && size > 0)) return failure("arguments", EINVAL);
  char tmp[kMaxPath];
  char dir[kMaxPath];
  if (std::snprintf(tmp, sizeof tmp, "%s.tmp", path) >= int(sizeof tmp) || !directory_of(path, dir)) {
    return failure("path", ENAMETOOLONG);
  }
  const int fd = ::open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return failure("open", errno);
  int error = write_all(fd, static_cast<const unsigned char*>(data), size);
  const char* step = "write";
  if (error == 0 && ::fsync(fd) != 0) {
    error = errno;
    step = "fsync";
  }
  if (::close(fd) != 0 && error == 0) {
    error = errno;
    step = "close";
  }
  if (error == 0 && ::rename(tmp, path) != 0) {
    error = errno;
    step = "rename";
  }
  if (error != 0) {
    (void)::unlink(tmp);
    return failure(step, error);
  }
  // the rename is in the directory: flush it too, or a power loss may bring back the old name
  const int dfd = ::open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return failure("open directory", errno);
  const int sync_error = ::fsync(dfd) != 0 ? errno : 0;
  (void)::close(dfd);
  if (sync_error != 0) return failure("fsync directory", sync_error);
  return FileResult{};
}

FileResult read_file(const char* path, void* buffer, std::size_t capacity, std::size_t& size) noexcept {
  size = 0;
  if (path == nullptr || (buffer == nullptr && capacity > 0)) return failure("arguments", EINVAL);
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return failure("open", errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    (void)::close(fd);
    return failure("stat", e);
  }
  if (!S_ISREG(st.st_mode)) {
    (void)::close(fd);
    return failure("not a regular file", EINVAL);
  }
  if (std::size_t(st.st_size) > capacity) {
    (void)::close(fd);
    size = std::size_t(st.st_size);
    return failure("too large", EFBIG);
  }
  unsigned char* out = static_cast<unsigned char*>(buffer);
  std::size_t total = 0;
  while (total < capacity) {
    const ssize_t n = ::read(fd, out + total, capacity - total);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      (void)::close(fd);
      return failure("read", e);
    }
    if (n == 0) break;
    total += std::size_t(n);
  }
  (void)::close(fd);
  size = total;
  return FileResult{};
}

}  // namespace coop::posix
