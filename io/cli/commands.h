// The subcommands of `hinfdob`, one per io/cli/<command>.cpp, and what they share.
// Each returns the process exit status: kExitOk, kExitUnsolved (the problem could
// not be solved), or throws io::InputError for bad input (main turns it into
// kExitBadInput with its one-line message).
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/format/spec.h"
#include "lft/margins.h"
#include "lft/state_space.h"
#include "synth/dob_analysis.h"

namespace hinfdob::cli {

inline constexpr int kExitOk = 0, kExitUnsolved = 1, kExitBadInput = 2;

int RunPlant(const std::string& spec_path, bool as_json);
int RunSdp(const std::string& path, bool as_json, bool trace = false);
int RunExportSdpa(const std::string& spec_path, const std::string& out_file);
int RunSynth(const std::string& spec_path, const std::string& out_dir, bool as_json, bool trace, bool strict = false);
int RunBode(const std::string& result_path, const std::string& out_dir, bool as_json);
int RunSimulate(const std::string& spec_path, const std::string& result_path, const std::string& plant_path,
                const std::string& out_dir,
                bool as_json);
int RunSweep(const std::string& spec_path, const std::string& grid_path, const std::string& out_dir, int threads,
             const std::string& shard);
int RunRobust(const std::string& result_path, const std::string& uncertainty_path, const std::string& out_dir,
              bool as_json);
int RunIdentifyList(const std::string& log_path, bool as_json);
struct IdentifyArgs {
  std::string log_path, input, output, excitation, spec_path, out_dir, structure;
  double sample_time = 0.0;
  bool as_json = false;
};
int RunIdentify(const IdentifyArgs& a);
/// Merges the report.html of each folder (or page) of `dirs` into `out_file`.
int RunReport(const std::vector<std::string>& dirs, const std::string& out_file, const std::string& title);
int RunCheck(const std::string& result_path, const std::string& baseline, const std::string& write_baseline);

/// Seconds since t.
double Since(std::chrono::steady_clock::time_point t);
/// The margins and bandwidth lines of synth's and bode's text report.
void PrintMargins(const char* label, const lft::LoopMargins& m);
void PrintAnalysis(const synth::DobAnalysis& a);

/// result.json written by synth: the document, its spec and its DOB.
struct LoadedResult {
  nlohmann::json doc;
  io::Spec spec;
  lft::StateSpace dob;
};
/// Errors are io::InputError naming the file and the JSON path.
LoadedResult LoadResult(const std::string& path);

}  // namespace hinfdob::cli
