// Running the hinfdob binary from tests: exit status, stdout, stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "scratch.h"

namespace hinfdob::testing {

struct CmdResult {
  int status = -1;
  std::string out, err;
};

/// Runs a shell command; stderr goes through a file of the scratch folder, one per call.
inline CmdResult ExecCommand(const std::string& command) {
  static int calls = 0;
  const std::string err_file = ScratchRoot() + "/stderr_" + std::to_string(calls++) + ".txt";
  const std::string cmd = "{ " + command + "; } 2>" + err_file;
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  std::remove(err_file.c_str());
  return r;
}

/// Runs `hinfdob ARGS`.
inline CmdResult Exec(const std::string& args) { return ExecCommand(std::string(HINFDOB_BINARY) + " " + args); }

/// The whole file as bytes ("" if missing).
inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace hinfdob::testing
