// Where a test process writes its files: one folder per process under the
// test's temporary folder, removed with its contents when the process exits,
// so repeated ctest runs leave nothing behind on a shared CI machine.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

namespace hinfdob::testing {

/// TempDir()/hinfdob_test_<pid>, made on first use. The process that made it
/// removes it at exit (a forked child leaves it to its parent); with
/// HINFDOB_KEEP_TEST_FILES set it stays, for looking at a failure's files.
inline const std::string& ScratchRoot() {
  struct Root {
    std::string path;
    pid_t owner;
    Root() : path(::testing::TempDir() + "/hinfdob_test_" + std::to_string(::getpid())), owner(::getpid()) {
      std::filesystem::remove_all(path);
      std::filesystem::create_directories(path);
    }
    ~Root() {
      if (::getpid() != owner || std::getenv("HINFDOB_KEEP_TEST_FILES")) return;
      std::error_code ec;  // a file a killed child still writes must not abort the exit
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Root root;
  return root.path;
}

/// A path `name` in the process's scratch folder, with nothing there yet.
inline std::string Scratch(const std::string& name) {
  const std::string p = ScratchRoot() + "/" + name;
  std::filesystem::remove_all(p);
  return p;
}

}  // namespace hinfdob::testing
