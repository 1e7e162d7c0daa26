// Running the csdp binary (Debian coinor-csdp) on an SDPA file, for the
// independent cross-checks in tests and benchmarks. Never a runtime dependency.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Dense>

extern char** environ;

namespace hinfdob::testing {

inline bool HaveCsdp() { return std::system("command -v csdp >/dev/null 2>&1") == 0; }

struct CsdpRun {
  int code = -1;        ///< csdp's exit code (0 solved, 3 partial success, 124 timeout)
  std::string status;   ///< "solved", "partial success", "timeout N s", "code N"
  double seconds = 0.0; ///< wall time of the csdp process from its spawn to its exit (no shell)
  /// CSDP's "Dual objective value": CSDP reads an SDPA file as max F_0.X s.t.
  /// F_i.X = c_i with dual min c^T y, so its dual is our primal c^T x. NaN if absent.
  double objective = std::nan("");
  double relative_gap = std::nan("");  ///< its "Real Relative Gap", NaN if absent
  int iterations = -1;  ///< its last "Iter: k" + 1 (k counts from 0), -1 if absent
  /// With want_solution: CSDP's y, which is our x (the first line of its solution file).
  Eigen::VectorXd x;
};

/// Runs csdp on `file`; its output and solution go to the temporary folder
/// (<name>.csdp.<pid>.txt / .sol, removed afterwards), never beside the data.
/// csdp is spawned directly (posix_spawnp, its output redirected by the spawn),
/// so that `seconds` is csdp's own process and not a shell's or timeout(1)'s
/// too; timeout_s > 0 kills it after that many seconds (status "timeout").
inline CsdpRun RunCsdp(const std::string& file, int timeout_s = 0, bool want_solution = false) {
  const std::string stem = (std::filesystem::temp_directory_path() / std::filesystem::path(file).filename()).string() +
                           ".csdp." + std::to_string(::getpid());
  const std::string out = stem + ".txt", sol = stem + ".sol";
  struct Cleanup {
    std::string a, b;
    ~Cleanup() {
      std::remove(a.c_str());
      std::remove(b.c_str());
    }
  } cleanup{out, sol};
  std::vector<std::string> args = {"csdp", file};
  if (want_solution) args.push_back(sol);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  CsdpRun r;
  pid_t pid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const int spawned = posix_spawnp(&pid, "csdp", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    r.status = "not started: " + std::string(std::strerror(spawned));
    return r;
  }
  // A watchdog kills csdp at the timeout; the wait itself blocks, so the time
  // has no polling granularity.
  std::mutex mu;
  std::condition_variable cv;
  bool exited = false, killed = false;
  std::thread watchdog;
  if (timeout_s > 0)
    watchdog = std::thread([&] {
      std::unique_lock<std::mutex> lock(mu);
      if (!cv.wait_for(lock, std::chrono::seconds(timeout_s), [&] { return exited; })) {
        killed = true;
        ::kill(pid, SIGKILL);
      }
    });
  int wstatus = 0;
  pid_t waited = -1;
  while ((waited = ::waitpid(pid, &wstatus, 0)) < 0 && errno == EINTR) {
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    std::lock_guard<std::mutex> lock(mu);
    exited = true;
  }
  cv.notify_all();
  if (watchdog.joinable()) watchdog.join();
  r.code = killed ? 124 : waited == pid && WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  r.status = r.code == 0   ? "solved"
             : r.code == 3 ? "partial success"
             : killed      ? "timeout " + std::to_string(timeout_s) + " s"
                           : "code " + std::to_string(r.code);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto pos = text.find("Dual objective value:");
  if (pos != std::string::npos) r.objective = std::atof(text.c_str() + pos + 21);
  const auto ipos = text.rfind("Iter:");
  if (ipos != std::string::npos) r.iterations = std::atoi(text.c_str() + ipos + 5) + 1;
  const auto gpos = text.find("Real Relative Gap:");
  if (gpos != std::string::npos) r.relative_gap = std::atof(text.c_str() + gpos + 18);
  if (want_solution) {
    std::ifstream sin(sol);
    std::string line;
    if (std::getline(sin, line)) {
      std::istringstream ls(line);
      std::vector<double> v;
      for (double d; ls >> d;) v.push_back(d);
      r.x = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    }
    std::remove(sol.c_str());
  }
  return r;
}

}  // namespace hinfdob::testing
