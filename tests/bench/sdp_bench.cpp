// make bench: the SDP solver on the SDPLIB subset, side by side with CSDP (when
// the csdp binary is installed) in the same run, and the ratio table.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "csdp_util.h"
#include "nlp_sdp_experiment.h"
#include "lmi/sdp_solver.h"
#include "io/format/spec.h"
#include "lmi/sdpa_io.h"
#include "synth/hinf_synthesis.h"

namespace {

using hinfdob::lmi::IpoptSdpSolver;
using hinfdob::lmi::ReadSdpaFile;
using hinfdob::lmi::SdpResult;

const char* kProblems[] = {"control1", "control2", "hinf1", "hinf2", "hinf3", "hinf4", "hinf7", "hinf9", "truss1", "theta1"};

std::string Dir() { return std::string(HINFDOB_SDPLIB_DIR); }


double Seconds(const std::chrono::steady_clock::time_point& t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Wall time of one CSDP run on the file (process start included, as the data README measures).
double CsdpSeconds(const std::string& file, std::string* status) {
  const hinfdob::testing::CsdpRun r = hinfdob::testing::RunCsdp(file);
  if (status) *status = r.status;
  return r.seconds;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

// The example's gamma-minimizing synthesis LMI, exported as an SDPA file so
// that CSDP solves exactly the same problem.
std::string ExampleLmiFile() {
  const auto spec = hinfdob::io::ParseSpecFile(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
  const auto gp = hinfdob::synth::BuildGeneralizedPlant(spec.Models());
  const std::string file = std::filesystem::temp_directory_path() / "hinfdob_example_gamma.dat-s";
  hinfdob::lmi::WriteSdpaFile(hinfdob::synth::GammaSdp(gp, hinfdob::synth::Formulation::kChangeOfVariables, nullptr), file);
  return file;
}

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const std::string example = ExampleLmiFile();
  const bool data = std::filesystem::exists(Dir());
  const bool csdp = hinfdob::testing::HaveCsdp();
  if (data) {
    for (const char* name : kProblems) {
      const std::string file = Dir() + "/" + name + ".dat-s";
      benchmark::RegisterBenchmark((std::string("sdp/ipopt-barrier/") + name).c_str(), [file](benchmark::State& st) {
        const auto p = ReadSdpaFile(file);
        const IpoptSdpSolver solver;
        for (auto _ : st) benchmark::DoNotOptimize(solver.Solve(p).primal_objective);
      })->Unit(benchmark::kMillisecond);
      if (csdp)
        benchmark::RegisterBenchmark((std::string("sdp/csdp-process/") + name).c_str(), [file](benchmark::State& st) {
          for (auto _ : st) benchmark::DoNotOptimize(CsdpSeconds(file, nullptr));
        })->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::RegisterBenchmark("sdp/ipopt-barrier/example_synthesis_lmi", [example](benchmark::State& st) {
    const auto p = ReadSdpaFile(example);
    const IpoptSdpSolver solver;
    for (auto _ : st) benchmark::DoNotOptimize(solver.Solve(p).primal_objective);
  })->Unit(benchmark::kMillisecond);
  benchmark::RunSpecifiedBenchmarks();

  if (!data) {
    std::printf("no SDPLIB data at %s: table skipped\n", Dir().c_str());
    return 0;
  }
  // Side-by-side table: medians of 7 alternating runs, so all three see the same
  // machine load: the default (the primal-dual phase, with the barrier path as
  // its fallback), the barrier path alone (primal_dual off: tangent predictor +
  // Ipopt's centering) and CSDP.
  hinfdob::lmi::SdpSolverOptions barrier;
  barrier.algorithm = hinfdob::lmi::SdpAlgorithm::kBarrierPredictor;
  std::printf("\n| problem | ours s | its (primal-dual) | status | objective | max DIMACS | barrier path s | its | status |"
              " CSDP s | its | CSDP | ours/CSDP time | ours/CSDP its |\n");
  std::printf("|---|---:|---:|---|---:|---:|---:|---:|---|---:|---:|---|---:|---:|\n");
  std::vector<std::pair<std::string, std::string>> rows;
  for (const char* name : kProblems) rows.push_back({name, Dir() + "/" + name + ".dat-s"});
  rows.push_back({"example synthesis LMI", example});
  std::vector<double> time_ratio, its_ours, its_barrier;
  for (const auto& [label, file] : rows) {
    const char* name = label.c_str();
    const auto p = ReadSdpaFile(file);
    const IpoptSdpSolver solver;
    std::vector<double> ours, bars, theirs;
    SdpResult r, rb;
    hinfdob::testing::CsdpRun cr;
    for (int k = 0; k < 7; ++k) {
      auto t0 = std::chrono::steady_clock::now();
      r = solver.Solve(p);
      ours.push_back(Seconds(t0));
      t0 = std::chrono::steady_clock::now();
      rb = solver.Solve(p, barrier);
      bars.push_back(Seconds(t0));
      if (csdp) {
        cr = hinfdob::testing::RunCsdp(file);
        theirs.push_back(cr.seconds);
      }
    }
    double worst = 0;
    for (double e : r.dimacs) worst = std::max(worst, std::abs(e));
    const double mo = Median(ours), mb = Median(bars);
    // The median iteration counts are over the SDPLIB problems only.
    if (label != "example synthesis LMI") {
      its_ours.push_back(r.iterations);
      its_barrier.push_back(rb.iterations);
    }
    if (csdp) {
      const double mc = Median(theirs);
      if (label != "example synthesis LMI") time_ratio.push_back(mo / mc);
      std::printf("| %s | %.4f | %d (%d) | %s | %.9g | %.1e | %.4f | %d | %s | %.4f | %d | %s | %.2f | %.2f |\n", name,
                  mo, r.iterations, r.primal_dual_iterations, hinfdob::lmi::ToString(r.status).c_str(),
                  r.primal_objective, worst, mb, rb.iterations, hinfdob::lmi::ToString(rb.status).c_str(), mc,
                  cr.iterations, cr.status.c_str(), mo / mc, static_cast<double>(r.iterations) / cr.iterations);
    } else {
      std::printf("| %s | %.4f | %d (%d) | %s | %.9g | %.1e | %.4f | %d | %s | - | - | not installed | - | - |\n", name,
                  mo, r.iterations, r.primal_dual_iterations, hinfdob::lmi::ToString(r.status).c_str(),
                  r.primal_objective, worst, mb, rb.iterations, hinfdob::lmi::ToString(rb.status).c_str());
    }
  }
  // Median of an even count: the mean of the middle two.
  auto median2 = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  std::printf("\nSDPLIB set: median Newton iterations %.1f (barrier path %.1f)", median2(its_ours), median2(its_barrier));
  if (!time_ratio.empty()) std::printf("; median time ratio ours/CSDP %.2f", median2(time_ratio));
  std::printf("\n");

  // The experiment of docs/benchmarks.md: the cone as det(X_b)^(1/n_b) >= 0
  // constraints for Ipopt's own primal-dual method.
  std::printf("\n| problem | ipopt-nlp experiment: status | its | objective | max DIMACS |\n|---|---|---:|---:|---:|\n");
  for (const char* name : kProblems) {
    const auto p = ReadSdpaFile(Dir() + "/" + name + ".dat-s");
    const SdpResult r = hinfdob::lmi::IpoptNlpSdpSolver().Solve(p);
    double worst = 0;
    for (double e : r.dimacs) worst = std::max(worst, std::abs(e));
    std::printf("| %s | %s | %d | %.9g | %.1e |\n", name, hinfdob::lmi::ToString(r.status).c_str(), r.iterations,
                r.primal_objective, worst);
  }
  return 0;
}
