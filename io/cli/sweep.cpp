// hinfdob sweep: one synthesis per grid point.
#include "io/cli/commands.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "io/format/json_path.h"
#include "io/format/spec.h"
#include "io/format/staged_dir.h"
#include "io/report/report_sections.h"
#include "io/sweep/sweep.h"

namespace hinfdob::cli {

int RunSweep(const std::string& spec_path, const std::string& grid_path, const std::string& out_dir, int threads,
             const std::string& shard) {
  using namespace hinfdob;
  const io::Spec spec = io::ParseSpecFile(spec_path);  // the base spec must be valid itself
  io::SweepGrid grid;
  try {
    grid = io::ParseGrid(io::ParseJsonFile(grid_path), spec.json);
  } catch (const io::InputError& e) {
    throw io::InputError(grid_path + ": " + e.what());
  }
  io::StagedDir out(out_dir, {spec_path, grid_path});
  io::SweepOptions o;
  o.threads = threads;
  if (!shard.empty()) {
    int k = 0, n = 0;
    char extra = 0;
    if (std::sscanf(shard.c_str(), "%d/%d%c", &k, &n, &extra) != 2 || n < 1 || k < 1 || k > n)
      throw io::InputError("--shard: expected K/N with 1 <= K <= N, got '" + shard + "'");
    o.shard = k, o.shards = n;
  }
  const bool tty = ::isatty(2);
  if (tty)
    o.progress = [](size_t done, size_t total) {
      const int width = 40, filled = static_cast<int>(width * done / std::max<size_t>(total, 1));
      std::fprintf(stderr, "\r  [%s%s] %zu/%zu", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), done, total);
      if (done == total) std::fprintf(stderr, "\n");
    };
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<nlohmann::json> lines = io::RunSweep(spec.json, grid, o);
  const double wall = Since(t0);
  std::string jsonl;
  for (const auto& l : lines) jsonl += l.dump() + "\n";
  const std::vector<size_t> front = io::ParetoFront(lines);
  out.WriteText("sweep.jsonl", jsonl);
  const int plotted = io::WriteParetoSvg(lines, front, out.File("pareto.svg").string());
  out.WriteText("report.html", io::ReportHtml(io::SingleReport(spec.name, io::SweepSection(lines, front, spec.name))));
  out.Commit();
  int ok = 0, failed = 0, no_bandwidth = 0;
  for (const auto& l : lines) {
    const bool good = l["status"] == "ok";
    ok += good;
    failed += !good;
    no_bandwidth += good && !l["d_to_dhat_3db_hz"].is_number();
  }
  std::printf("swept %zu of %zu grid points (shard %d/%d) on %d workers in %.1f s: %d ok, %d failed\n",
              lines.size(), grid.size(), o.shard, o.shards,
              threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())), wall, ok,
              failed);
  std::printf("Pareto front (max bandwidth, min noise peak): %zu points\n", front.size());
  std::vector<size_t> by_noise = front;
  std::sort(by_noise.begin(), by_noise.end(), [&](size_t a, size_t b) {
    return lines[a]["n_to_dhat_peak_db"].get<double>() < lines[b]["n_to_dhat_peak_db"].get<double>();
  });
  for (size_t i : by_noise)
    std::printf("  n -> d_hat peak %7.2f dB   d -> d_hat -3 dB %.3f Hz\n", lines[i]["n_to_dhat_peak_db"].get<double>(),
                lines[i]["d_to_dhat_3db_hz"].get<double>());
  if (no_bandwidth > 0)
    std::printf("  %d ok point%s without a -3 dB bandwidth (d_hat never falls 3 dB below d) left off the front\n",
                no_bandwidth, no_bandwidth > 1 ? "s" : "");
  if (plotted == 0)
    std::printf("  pareto.svg not written: no ok point has both a -3 dB bandwidth and a noise peak\n");
  std::printf("wrote %s/report.html, sweep.jsonl%s\n", out_dir.c_str(), plotted > 0 ? ", pareto.svg" : "");
  return kExitOk;
}

}  // namespace hinfdob::cli
