// hinfdob commands: helpers they share.
#include "io/cli/commands.h"

#include <chrono>
#include <cstdio>
#include <string>

#include "io/format/json_path.h"
#include "io/format/result.h"
#include "io/format/spec.h"

namespace hinfdob::cli {

double Since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
void PrintMargins(const char* label, const hinfdob::lft::LoopMargins& m) {
  std::printf("  %-20s PM %.2f deg at %.4g rad/s, GM %.2f dB at %.4g rad/s, DM %.4g s, disk alpha %.4f "
              "(+-%.2f dB, +-%.2f deg)%s\n",
              label, m.phase_margin_deg, m.phase_margin_w, m.gain_margin_db, m.gain_margin_w, m.delay_margin_s,
              m.disk.alpha, m.disk.gain_margin_db, m.disk.phase_margin_deg,
              m.closed_loop_stable ? "" : "  CLOSED LOOP UNSTABLE");
  if (m.gain_crossovers.size() > 1 || m.phase_crossovers.size() > 1) {
    std::printf("  %-20s", "");
    for (const auto& g : m.gain_crossovers) std::printf(" |L|=1 at %.4g (PM %.1f)", g.w, g.phase_margin_deg);
    for (const auto& p : m.phase_crossovers) std::printf(" -180 at %.4g (GM %.1f dB)", p.w, p.gain_margin_db);
    std::printf("\n");
  }
}
void PrintAnalysis(const hinfdob::synth::DobAnalysis& a) {
  PrintMargins("margins, baseline", a.baseline);
  PrintMargins("margins, with DOB", a.with_dob);
  const auto& b = a.bandwidth;
  std::string band, bw;
  char buf[160];
  if (b.band_why.empty()) {
    std::snprintf(buf, sizeof buf, "within +-%.0f dB from %.3g to %.3g Hz", hinfdob::synth::kBandDb, b.band_low_hz,
                  b.band_high_hz);
    band = buf;
  } else {
    band = b.band_why;
  }
  if (b.bw_3db_why.empty()) {
    std::snprintf(buf, sizeof buf, "-3 dB at %.3f Hz", b.bw_3db_hz);
    bw = buf;
  } else {
    bw = "no -3 dB point (" + b.bw_3db_why + ")";
  }
  std::printf("  d -> d_hat           %s, %s, DC %.2f dB, peak %.2f dB\n", band.c_str(), bw.c_str(), b.dc_gain_db,
              b.d_peak_db);
  std::printf("  n -> d_hat           peak %.2f dB at %.3f Hz\n", b.n_peak_db, b.n_peak_hz);
}
LoadedResult LoadResult(const std::string& path) {
  using namespace hinfdob;
  LoadedResult l;
  l.doc = io::ParseJsonFile(path);
  if (!l.doc.is_object() || !l.doc.contains("spec"))
    throw io::InputError(path + ": spec: missing (not a result.json of hinfdob synth " HINFDOB_VERSION "?)");
  try {
    l.spec = io::ParseSpec(l.doc["spec"]);
  } catch (const io::InputError& e) {
    throw io::InputError(path + ": spec." + e.what());
  }
  l.dob = io::DobFromResult(l.doc, path, l.spec.sample_time);
  return l;
}

}  // namespace hinfdob::cli
