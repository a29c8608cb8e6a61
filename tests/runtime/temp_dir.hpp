// A fresh directory (mode 0700) under TMPDIR for one test, removed with everything in it.
#pragma once

#include <CppUTest/TestHarness.h>

#include <cstdlib>
#include <string>

namespace coop::test {

struct TempDir {
  std::string path;
  explicit TempDir(const char* prefix = "coop-test") {
    const char* base = std::getenv("TMPDIR");
    std::string t = std::string(base ? base : "/tmp") + "/" + prefix + "-XXXXXX";
    CHECK(::mkdtemp(&t[0]) != nullptr);
    path = t;
  }
  ~TempDir() { (void)std::system(("rm -rf '" + path + "'").c_str()); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] std::string file(const char* name) const { return path + "/" + name; }
};

}  // namespace coop::test
