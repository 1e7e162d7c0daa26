#include "io/report/check.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "io/format/json_path.h"

namespace hinfdob::io {

namespace {
using nlohmann::json;

const json* Lookup(const json& root, const std::string& dotted) {
  const json* cur = &root;
  size_t start = 0;
  while (start <= dotted.size()) {
    const size_t dot = dotted.find('.', start);
    const std::string key = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!cur->is_object() || !cur->contains(key)) return nullptr;
    cur = &(*cur)[key];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return cur;
}

std::string G(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

const MetricInfo* Info(const std::string& path) {
  for (const auto& m : KnownMetrics())
    if (m.path == path) return &m;
  return nullptr;
}
}  // namespace

// 2 dB: the default slack of a gain-range end (10^(2/20)).
constexpr double kGainRangeSlack = 1.2589254117941673;

const std::vector<MetricInfo>& KnownMetrics() {
  static const std::vector<MetricInfo> k = [] {
    std::vector<MetricInfo> v = {
        {"gamma", false, false, "verified closed-loop H-inf norm"},
        {"gamma_lmi", false, false, "the LMI's gamma"},
        {"closed_loop.spectral_radius", false, false, "closed-loop spectral radius"},
        {"float32.gamma_rel_change", false, false, "gamma change of the float32 DOB"},
        {"bandwidth.d_to_dhat_3db_hz", false, true, "-3 dB bandwidth of d -> d_hat"},
        {"bandwidth.d_to_dhat_band_high_hz", false, true, "upper edge of the +-1 dB band of d -> d_hat"},
        {"bandwidth.d_to_dhat_peak_db", false, false, "peak of d -> d_hat"},
        {"bandwidth.n_to_dhat_peak_db", false, false, "peak of n -> d_hat"},
    };
    v.push_back({"robust.hinf.gain_range_low", false, false, "lowest stable gain in series with G (velocity loop)"});
    v.push_back({"robust.hinf.gain_range_high", true, true, "highest stable gain in series with G (velocity loop)"});
    v.push_back({"robust.hinf.delay_margin_samples", false, true, "extra delay tolerated, whole samples"});
    v.push_back({"robust.hinf.multiplicative_margin", true, true, "1 / ||W_m T||_inf (with a multiplicative weight)"});
    v.push_back({"robust.hinf.flexible_modes_stable_fraction", false, true, "stable fraction of the flexible-mode grid"});
    for (const char* loop : {"baseline", "dob"}) {
      const std::string p = std::string("margins.") + loop + ".";
      v.push_back({p + "gain_margin_abs_db", true, true, "smallest |gain margin|"});
      v.push_back({p + "phase_margin_deg", true, true, "smallest phase margin"});
      v.push_back({p + "delay_margin_s", true, true, "delay margin"});
      v.push_back({p + "disk_margin.alpha", false, true, "symmetric disk margin alpha"});
      v.push_back({p + "disk_margin.gain_margin_db", true, true, "disk gain margin"});
      v.push_back({p + "disk_margin.phase_margin_deg", false, true, "disk phase margin"});
      v.push_back({p + "closed_loop_spectral_radius", false, false, "loop's closed-loop spectral radius"});
    }
    return v;
  }();
  return k;
}

std::vector<Bound> ParseBaseline(const json& doc, const std::string& source) {
  (void)source;
  CheckKeys(doc, "", {"hinfdob_baseline", "metrics", "comment"}, {"metrics"});
  if (doc.contains("hinfdob_baseline") && GetInt(doc["hinfdob_baseline"], "hinfdob_baseline") != 1)
    Fail("hinfdob_baseline", "unsupported version (expected 1)");
  const json& m = GetObject(doc["metrics"], "metrics");
  if (m.empty()) Fail("metrics", "no metrics to check");
  std::vector<std::string> names;
  for (const auto& k : KnownMetrics()) names.push_back(k.path);
  std::vector<Bound> out;
  for (auto it = m.begin(); it != m.end(); ++it) {
    const std::string path = "metrics." + it.key();
    if (!Info(it.key())) {
      const std::string near = ClosestName(it.key(), names);
      Fail(path, "unknown metric" + (near.empty() ? std::string(" (see docs/commands.md for the list)")
                                                  : " (did you mean '" + near + "'?)"));
    }
    CheckKeys(it.value(), path, {"min", "max", "reference", "abs_tol", "rel_tol"}, {});
    Bound b;
    b.metric = it.key();
    const json& o = it.value();
    if (o.contains("min")) b.has_min = true, b.min = GetNumber(o["min"], JoinPath(path, "min"));
    if (o.contains("max")) b.has_max = true, b.max = GetNumber(o["max"], JoinPath(path, "max"));
    if (o.contains("reference")) b.has_ref = true, b.reference = GetNumber(o["reference"], JoinPath(path, "reference"));
    if (o.contains("abs_tol")) b.abs_tol = GetNumber(o["abs_tol"], JoinPath(path, "abs_tol"));
    if (o.contains("rel_tol")) b.rel_tol = GetNumber(o["rel_tol"], JoinPath(path, "rel_tol"));
    for (const char* k : {"min", "max", "reference", "abs_tol", "rel_tol"})
      if (o.contains(k) && !std::isfinite(o[k].get<double>())) Fail(JoinPath(path, k), "must be a finite number");
    if (b.abs_tol < 0) Fail(JoinPath(path, "abs_tol"), "must be >= 0");
    if (b.rel_tol < 0) Fail(JoinPath(path, "rel_tol"), "must be >= 0");
    if (b.has_ref && !std::isfinite(b.abs_tol + b.rel_tol * std::abs(b.reference)))
      Fail(path, "the tolerance abs_tol + rel_tol * |reference| overflows (not a finite number)");
    if ((o.contains("abs_tol") || o.contains("rel_tol")) && !b.has_ref)
      Fail(path, "abs_tol/rel_tol need a reference");
    if (b.has_ref && !o.contains("abs_tol") && !o.contains("rel_tol")) Fail(path, "reference needs abs_tol or rel_tol");
    if (!b.has_min && !b.has_max && !b.has_ref) Fail(path, "needs min, max or reference");
    if (b.has_min && b.has_max && b.min > b.max) Fail(path, "min > max");
    out.push_back(b);
  }
  return out;
}

std::vector<CheckRow> CheckResult(const json& result, const std::vector<Bound>& bounds) {
  std::vector<CheckRow> rows;
  for (const Bound& b : bounds) {
    CheckRow r;
    r.metric = b.metric;
    std::string bound;
    if (b.has_min) bound += ">= " + G(b.min);
    if (b.has_max) bound += std::string(bound.empty() ? "" : ", ") + "<= " + G(b.max);
    if (b.has_ref) bound += std::string(bound.empty() ? "" : ", ") + G(b.reference) + " +- " +
                            G(b.abs_tol + b.rel_tol * std::abs(b.reference));
    r.bound = bound;
    const json* v = Lookup(result, b.metric);
    double x = std::nan("");
    if (v && v->is_number()) {
      x = v->get<double>();
    } else if (v && v->is_null() && Info(b.metric)->null_is_infinite) {
      x = INFINITY;
    }
    if (std::isnan(x)) {
      r.value = v ? "null" : "missing";
      r.ok = false;
    } else {
      r.value = G(x);
      r.ok = (!b.has_min || x >= b.min) && (!b.has_max || x <= b.max) &&
             (!b.has_ref || std::abs(x - b.reference) <= b.abs_tol + b.rel_tol * std::abs(b.reference));
    }
    rows.push_back(r);
  }
  return rows;
}

std::string FormatCheckTable(const std::vector<CheckRow>& rows) {
  size_t w = 6;
  for (const auto& r : rows) w = std::max(w, r.metric.size());
  std::string s;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-*s  %-12s  %-26s  %s\n", static_cast<int>(w), "metric", "value", "bound", "result");
  s += buf;
  int fails = 0;
  for (const auto& r : rows) {
    std::snprintf(buf, sizeof buf, "%-*s  %-12s  %-26s  %s\n", static_cast<int>(w), r.metric.c_str(), r.value.c_str(),
                  r.bound.c_str(), r.ok ? "ok" : "FAIL");
    s += buf;
    fails += !r.ok;
  }
  std::snprintf(buf, sizeof buf, "%d of %zu checks %s\n", fails ? fails : static_cast<int>(rows.size()), rows.size(),
                fails ? "FAILED" : "passed");
  s += buf;
  return s;
}

json WriteBaselineJson(const json& result) {
  json metrics = json::object();
  auto put = [&](const std::string& path, json bound) {
    const json* v = Lookup(result, path);
    if (!v || !v->is_number()) return;
    // 6 digits: a file people edit. strtod, not std::stod: the latter throws on
    // a subnormal (ERANGE) that strtod returns correctly rounded.
    for (auto& [k, b] : bound.items()) {
      const double x = b.get<double>();
      if (!std::isfinite(x)) Fail(path, "value " + G(v->get<double>()) + " gives a non-finite " + k + " bound");
      b = std::strtod(G(x).c_str(), nullptr);
    }
    metrics[path] = bound;
  };
  auto val = [&](const std::string& path) { return Lookup(result, path)->get<double>(); };
  auto num = [&](const std::string& path) {
    const json* v = Lookup(result, path);
    return v && v->is_number();
  };
  if (num("gamma")) put("gamma", {{"max", val("gamma") * 1.01}});
  if (num("closed_loop.spectral_radius")) {
    const double r = val("closed_loop.spectral_radius");
    put("closed_loop.spectral_radius", {{"max", r + 0.5 * (1.0 - r)}});
  }
  const std::string m = "margins.dob.";
  if (num(m + "phase_margin_deg")) put(m + "phase_margin_deg", {{"min", val(m + "phase_margin_deg") - 5.0}});
  if (num(m + "gain_margin_abs_db")) put(m + "gain_margin_abs_db", {{"min", val(m + "gain_margin_abs_db") - 1.0}});
  if (num(m + "delay_margin_s")) put(m + "delay_margin_s", {{"min", val(m + "delay_margin_s") * 0.8}});
  if (num(m + "disk_margin.alpha")) put(m + "disk_margin.alpha", {{"min", val(m + "disk_margin.alpha") * 0.9}});
  const std::string b = "bandwidth.";
  if (num(b + "d_to_dhat_3db_hz")) put(b + "d_to_dhat_3db_hz", {{"min", val(b + "d_to_dhat_3db_hz") * 0.9}});
  if (num(b + "d_to_dhat_band_high_hz"))
    put(b + "d_to_dhat_band_high_hz", {{"min", val(b + "d_to_dhat_band_high_hz") * 0.9}});
  if (num(b + "n_to_dhat_peak_db")) put(b + "n_to_dhat_peak_db", {{"max", val(b + "n_to_dhat_peak_db") + 1.0}});
  // Robustness on the spec's plant family: the gain range may shrink by 2 dB at
  // each end, the delay margin by 20 % (as delay_margin_s), the multiplicative
  // margin by 10 %, the stable part of the mode grid by 5 points.
  const std::string r = "robust.hinf.";
  if (num(r + "gain_range_low")) put(r + "gain_range_low", {{"max", val(r + "gain_range_low") * kGainRangeSlack}});
  if (num(r + "gain_range_high")) put(r + "gain_range_high", {{"min", val(r + "gain_range_high") / kGainRangeSlack}});
  if (num(r + "delay_margin_samples"))
    put(r + "delay_margin_samples", {{"min", std::floor(val(r + "delay_margin_samples") * 0.8)}});
  if (num(r + "multiplicative_margin"))
    put(r + "multiplicative_margin", {{"min", val(r + "multiplicative_margin") * 0.9}});
  if (num(r + "flexible_modes_stable_fraction"))
    put(r + "flexible_modes_stable_fraction",
        {{"min", std::max(0.0, val(r + "flexible_modes_stable_fraction") - 0.05)}});
  return {{"hinfdob_baseline", 1},
          {"comment", "written by hinfdob check --write-baseline; edit the bounds to taste"},
          {"metrics", metrics}};
}

}  // namespace hinfdob::io
