// Whole-file reads and atomic replacement (coop/platform/posix/file_io.hpp).
#include <CppUTest/TestHarness.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#include "coop/platform/posix/file_io.hpp"

#include "temp_dir.hpp"

using coop::posix::FileResult;
using coop::posix::read_file;
using coop::posix::write_file_atomically;

namespace {

using coop::test::TempDir;

/// A fresh directory under TMPDIR for one test, removed with what is in it.

std::string read_text(const std::string& path) {
  char buf[256];
  std::size_t n = 0;
  const FileResult r = read_file(path.c_str(), buf, sizeof buf, n);
  CHECK(r.ok());
  return std::string(buf, n);
}

bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

}  // namespace

TEST_GROUP(FileIo){};

TEST(FileIo, AtomicWriteReplacesTheFileAndLeavesNoTemporary) {
  TempDir d("coop-file-io");
  const std::string f = d.file("skill.bin");
  CHECK(write_file_atomically(f.c_str(), "first", 5).ok());
  STRCMP_EQUAL("first", read_text(f).c_str());
  CHECK(write_file_atomically(f.c_str(), "second version", 14).ok());
  STRCMP_EQUAL("second version", read_text(f).c_str());
  CHECK_FALSE(exists(f + ".tmp"));
  struct stat st {};
  CHECK(::stat(f.c_str(), &st) == 0);
  CHECK_EQUAL(0600, int(st.st_mode & 0777));  // owner only
  CHECK(write_file_atomically(f.c_str(), nullptr, 0).ok());  // an empty file is a file
  STRCMP_EQUAL("", read_text(f).c_str());
}

TEST(FileIo, AFailedWriteLeavesThePreviousFileIntact) {
  TempDir d("coop-file-io");
  const std::string f = d.file("skill.bin");
  CHECK(write_file_atomically(f.c_str(), "kept", 4).ok());
  // the temporary's name is taken by a directory: the write cannot even start
  CHECK(::mkdir((f + ".tmp").c_str(), 0700) == 0);
  const FileResult r = write_file_atomically(f.c_str(), "lost", 4);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL("open", r.step);
  CHECK_EQUAL(EISDIR, r.error);
  STRCMP_EQUAL("kept", read_text(f).c_str());
  CHECK(::rmdir((f + ".tmp").c_str()) == 0);
  // the target is a directory: written, flushed, then the rename fails; the temporary is removed
  CHECK(::mkdir(d.file("dir").c_str(), 0700) == 0);
  const std::string inside = d.file("dir") + "/x";
  CHECK(write_file_atomically(inside.c_str(), "x", 1).ok());
  const FileResult r2 = write_file_atomically(d.file("dir").c_str(), "y", 1);
  CHECK_FALSE(r2.ok());
  STRCMP_EQUAL("rename", r2.step);
  CHECK_FALSE(exists(d.file("dir") + ".tmp"));
  STRCMP_EQUAL("x", read_text(inside).c_str());
  // a directory that does not exist
  const FileResult r3 = write_file_atomically(d.file("missing/skill.bin").c_str(), "z", 1);
  CHECK_EQUAL(ENOENT, r3.error);
}

TEST(FileIo, ReadRefusesWhatDoesNotFitAndWhatIsNotAFile) {
  TempDir d("coop-file-io");
  const std::string f = d.file("big");
  CHECK(write_file_atomically(f.c_str(), "0123456789", 10).ok());
  char buf[4] = {'a', 'b', 'c', 'd'};
  std::size_t n = 0;
  FileResult r = read_file(f.c_str(), buf, sizeof buf, n);
  CHECK_EQUAL(EFBIG, r.error);
  STRCMP_EQUAL("too large", r.step);
  CHECK_EQUAL(10u, n);  // the size it has
  CHECK_EQUAL('a', buf[0]);  // nothing read
  char exact[10];
  r = read_file(f.c_str(), exact, sizeof exact, n);
  CHECK(r.ok());
  CHECK_EQUAL(10u, n);
  CHECK(std::memcmp(exact, "0123456789", 10) == 0);
  r = read_file(d.path.c_str(), exact, sizeof exact, n);
  CHECK_FALSE(r.ok());
  r = read_file(d.file("none").c_str(), exact, sizeof exact, n);
  CHECK_EQUAL(ENOENT, r.error);
  STRCMP_EQUAL("open", r.step);
}
