// make bench (second part): end-to-end synthesis on the example (generalized
// order 9) and on generated specs whose generalized plant has order 14, 24, 34,
// 44 (HINFDOB_BENCH_ORDERS=14,24 for a quick run), side by side with CSDP on the
// exported LMIs of the same spec in the same run: medians of AlternatingRuns
// runs, ours and CSDP's one after the other, so both see the same load. Each
// synthesis runs in a forked child (a fresh process, as CSDP's is), so its
// peak memory (ru_maxrss of that child) is its own.
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "csdp_util.h"
#include "flexible_spec.h"
#include "shell_util.h"
#include "io/codegen/c_header.h"
#include "io/format/spec.h"
#include "synth/design.h"
#include "lmi/sdpa_io.h"
#include "synth/hinf_synthesis.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Run {
  bool ok = false;
  double seconds = 0.0, gamma = 0.0, gamma_min = 0.0, lower_bound = 0.0;
  double gamma_solve_s = 0.0;  // the gamma solve alone (what CSDP's time is: one LMI solve)
  int iterations = 0;          // its Newton iterations
  long peak_kib = 0;
  std::string message;
};

// One synthesis in a child process: time, verified gamma, peak RSS.
Run SynthInChild(const nlohmann::json& doc, double time_limit_s) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    auto spec = hinfdob::io::ParseSpec(doc);
    spec.synthesis.time_limit_s = time_limit_s;
    spec.synthesis.max_iterations = 100000;
    const auto t0 = Clock::now();
    const auto gp = hinfdob::synth::BuildGeneralizedPlant(spec.Models());
    const auto r = hinfdob::synth::SynthesizeDob(gp, spec.synthesis);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    char buf[512];
    const int n = std::snprintf(buf, sizeof buf, "%d %.6f %.9g %.9g %.9g %.6f %d %s", r.ok() ? 1 : 0, s, r.gamma,
                                r.gamma_min_lmi, r.gamma_lower_bound.value_or(0.0), r.gamma_solve.time_s, r.gamma_solve.iterations,
                                r.ok() ? "verified" : r.message.substr(0, 300).c_str());
    if (write(fd[1], buf, n) < 0) _exit(2);
    _exit(0);
  }
  close(fd[1]);
  std::string out;
  char buf[512];
  for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) > 0;) out.append(buf, n);
  close(fd[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  Run r;
  std::istringstream in(out);
  int ok = 0;
  in >> ok >> r.seconds >> r.gamma >> r.gamma_min >> r.lower_bound >> r.gamma_solve_s >> r.iterations;
  std::getline(in, r.message);
  r.ok = ok == 1;
  r.peak_kib = ru.ru_maxrss;
  return r;
}


// Runs of each side in the table, alternating (the machine is shared): more where
// a run takes tens of milliseconds and a median of five moves by 15 % between
// sessions (the example, order 14), five where a run takes seconds.
int AlternatingRuns(double seconds) { return seconds < 0.1 ? 21 : 5; }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? std::nan("") : v[v.size() / 2];
}

std::vector<int> Orders() {
  std::vector<int> v;
  const char* env = std::getenv("HINFDOB_BENCH_ORDERS");
  std::stringstream ss(env ? env : "14,24,34,44");
  for (std::string t; std::getline(ss, t, ',');) v.push_back(std::stoi(t));
  return v;
}

}  // namespace


// The header's step for a Cortex-M4F (arm-none-eabi-gcc -O2): bytes of each
// function and instructions in _step (with what the compiler inlined into it),
// tables in .rodata, and the multiply-adds the generator counts.
void HeaderOnTarget(const nlohmann::json& doc, const std::string& label) {
  using namespace hinfdob;
  const io::Spec spec = io::ParseSpec(doc);
  const synth::DobDesign d = synth::DesignDob(spec.Models(), spec.synthesis, synth::DesignOptions::DesignOnly());
  if (!d.ok()) {
    std::printf("| %s | %s |\n", label.c_str(), d.message.c_str());
    return;
  }
  const auto& r = d.synthesis;
  const io::HeaderPlan plan = io::PlanHeader(spec, d.modal, r.dob, d.parts);
  const std::string dir = (std::filesystem::temp_directory_path() / ("hinfdob_m4_" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  struct RemoveAtExit {
    std::string d;
    ~RemoveAtExit() {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  } cleanup{dir};
  const std::string h = dir + "/" + spec.name + "_dob.h", c = dir + "/m4.c", o = dir + "/m4.o";
  std::FILE* f = std::fopen(h.c_str(), "w");
  std::fputs(io::GenerateHeader(spec, plan, r.gamma, d.float32).c_str(), f);
  std::fclose(f);
  std::string up = spec.name;
  for (char& ch : up) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  f = std::fopen(c.c_str(), "w");
  std::fprintf(f, "#define %s_DOB_IMPLEMENTATION\n#include \"%s\"\n", up.c_str(), h.c_str());
  std::fclose(f);
  const std::string cc = "arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -std=c99 -O2 -c -o " +
                         o + " " + c + " 2>&1";
  const std::string err = hinfdob::testing::Capture(cc);
  if (!std::filesystem::exists(o)) {
    std::printf("| %s | arm-none-eabi-gcc failed: %s |\n", label.c_str(), err.c_str());
    return;
  }
  auto sym_size = [&](const std::string& name) {
    std::istringstream in(hinfdob::testing::Capture("arm-none-eabi-nm -S " + o));
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string addr, size, type, sym;
      if (ls >> addr >> size >> type >> sym && sym == name) return std::strtol(size.c_str(), nullptr, 16);
    }
    return 0L;
  };
  const std::string dis = hinfdob::testing::Capture("arm-none-eabi-objdump -d --no-show-raw-insn " + o);
  // instructions of one sample's work: _step and what it calls (_output, _advance)
  long insns = 0;
  for (const char* fn : {"_dob_step", "_dob_output", "_dob_advance"}) {
    const std::string head = "<" + spec.name + fn + ">:";
    const size_t at = dis.find(head);
    if (at == std::string::npos) continue;
    std::istringstream in(dis.substr(at + head.size()));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line) && !line.empty()) ++insns;
  }
  std::istringstream sz(hinfdob::testing::Capture("arm-none-eabi-size -A " + o));
  std::string line;
  long text = 0, rodata = 0;
  while (std::getline(sz, line)) {
    std::istringstream ls(line);
    std::string sec;
    long bytes = 0;
    if (!(ls >> sec >> bytes)) continue;
    if (sec == ".text") text = bytes;
    if (sec == ".rodata") rodata = bytes;
  }
  const int n = static_cast<int>(r.dob.order());
  std::printf("| %s | %d | %s | %d | %d | %ld | %ld | %ld | %ld | %ld | %ld |\n", label.c_str(), n,
              plan.modal.modal ? "modal" : "dense", plan.macs_per_step, n * n + 3 * n + 2,
              sym_size(spec.name + "_dob_step"), sym_size(spec.name + "_dob_output"), sym_size(spec.name + "_dob_advance"),
              insns, text, rodata);
}

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const bool csdp = hinfdob::testing::HaveCsdp();
  // The rows: the example, then the generated specs.
  struct Entry {
    std::string label, name;
    nlohmann::json doc;
  };
  std::vector<Entry> entries;
  {
    std::ifstream ex(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
    entries.push_back({"9 (example)", "example", nlohmann::json::parse(ex)});
  }
  for (int order : Orders())
    entries.push_back({std::to_string(order), "flexible_order_" + std::to_string(order), hinfdob::testing::FlexibleSpec(order)});
  // sized up front: the benchmarks hold pointers into them
  std::vector<Run> ours(entries.size()), tight(entries.size());
  for (size_t k = 0; k < entries.size(); ++k) {
    // the default synthesis, and the same with backoff 0 (the DOB from the
    // gamma_min point: no conditioning margin)
    for (int b = 0; b < 2; ++b) {
      nlohmann::json doc = entries[k].doc;
      if (b == 1) doc["synthesis"]["backoff"] = 0.0;
      Run* out = b == 0 ? &ours[k] : &tight[k];
      benchmark::RegisterBenchmark(
          ("synth/" + entries[k].name + (b == 1 ? "/backoff_0" : "")).c_str(),
          [doc, out](benchmark::State& st) {
            for (auto _ : st) *out = SynthInChild(doc, 3600.0);
            st.counters["gamma"] = out->gamma;
            st.counters["peak_MiB"] = out->peak_kib / 1024.0;
          })
          ->Iterations(1)
          ->Unit(benchmark::kSecond);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  // CSDP on (a) the estimator LMI without the variable bounds (the problem our
  // synthesis solves, minus the bounds on which CSDP only reaches partial
  // success), its point turned into a DOB and verified by our code; (b) the
  // change-of-variables LMI as exported before the observer forms (bounded: the
  // file the CSDP times were measured on).
  std::printf("\nMedians of %s alternating runs (ours, CSDP on the estimator LMI); the backoff-0 synthesis and CSDP on"
              " the change-of-variables LMI once.\n", "5-21 (21 where a synthesis takes under 0.1 s)");
  std::printf("\n| order of P | ours s | status | verified gamma | backoff 0: s | verified gamma | gamma_min |"
              " lower bound | peak MiB | gamma solve s (Newton its) | CSDP s, estimator LMI | CSDP | objective |"
              " CSDP's DOB verified | ours / CSDP | gamma solve / CSDP | CSDP s, change-of-variables LMI | CSDP |"
              " ours / CSDP |\n");
  std::printf("|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---|---:|\n");
  for (size_t k = 0; k < entries.size(); ++k) {
    const nlohmann::json& doc = entries[k].doc;
    std::string cstat[2] = {"not installed", "not installed"};
    Run o = ours[k];
    std::vector<double> ours_s, ours_solve_s, csdp_s;
    double cs[2] = {std::nan(""), std::nan("")}, cobj = std::nan(""), cver = std::nan("");
    if (csdp) {
      const auto spec = hinfdob::io::ParseSpec(doc);
      const auto gp = hinfdob::synth::BuildGeneralizedPlant(spec.Models());
      for (int b = 0; b < 2; ++b) {
        const std::string file = (std::filesystem::temp_directory_path() /
                                  ("hinfdob_" + entries[k].name + (b == 0 ? "_estimator" : "_cov") + ".dat-s"))
                                     .string();
        hinfdob::lmi::WriteSdpaFile(
            hinfdob::synth::GammaSdp(gp, b == 0 ? hinfdob::synth::Formulation::kEstimator : hinfdob::synth::Formulation::kChangeOfVariables,
                                       nullptr, b == 1), file);
        hinfdob::testing::CsdpRun run = hinfdob::testing::RunCsdp(file, 120, b == 0);
        if (b == 0) {
          // alternating: ours (a fresh child), then CSDP again
          csdp_s.push_back(run.seconds);
          const int runs = AlternatingRuns(ours[k].seconds);
          for (int i = 0; i < runs; ++i) {
            const Run again = i == 0 ? ours[k] : SynthInChild(doc, 3600.0);
            ours_s.push_back(again.seconds);
            ours_solve_s.push_back(again.gamma_solve_s);
            if (i + 1 < runs) csdp_s.push_back(hinfdob::testing::RunCsdp(file, 120).seconds);
          }
          run.seconds = Median(csdp_s);
          o.seconds = Median(ours_s);
          o.gamma_solve_s = Median(ours_solve_s);
        }
        cs[b] = run.seconds, cstat[b] = run.status;
        if (b == 0) {
          cobj = run.objective;
          const auto v = hinfdob::synth::VerifyObserverPoint(gp, run.x, hinfdob::synth::Formulation::kEstimator);
          cver = v.ok ? v.gamma : std::nan("");
        }
        std::remove(file.c_str());
      }
    }
    const Run& t = tight[k];
    char tg[32];
    std::snprintf(tg, sizeof tg, "%.7f", t.gamma);
    std::printf("| %s | %.3f | %s | %.6f | %.2f | %s | %.7f | %.7f | %.1f | %.3f (%d) | %.3f | %s | %.7f | %.7f | %.2f |"
                " %.2f | %.1f | %s | %.2f |\n",
                entries[k].label.c_str(), o.seconds, o.ok ? "verified" : ("failed: " + o.message).c_str(), o.gamma, t.seconds,
                t.ok ? tg : ("failed: " + t.message).c_str(), o.gamma_min, o.lower_bound, o.peak_kib / 1024.0,
                o.gamma_solve_s, o.iterations, cs[0], cstat[0].c_str(), cobj, cver, o.seconds / cs[0],
                o.gamma_solve_s / cs[0], cs[1], cstat[1].c_str(), o.seconds / cs[1]);
    std::fflush(stdout);
  }
  if (std::system("arm-none-eabi-gcc --version > /dev/null 2>&1") != 0) {
    std::printf("\nheader on the target: arm-none-eabi-gcc not installed\n");
    return 0;
  }
  std::printf("\nThe header's step on a Cortex-M4F (arm-none-eabi-gcc -O2, bytes)\n\n| spec | DOB order | realization | multiply-adds | dense would be | _step B | _output B |"
              " _advance B | instructions (step + output + advance) | .text B | .rodata B |\n|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  HeaderOnTarget(entries[0].doc, "example");
  HeaderOnTarget(hinfdob::testing::FlexibleSpec(44), "generalized order 44");
  return 0;
}
