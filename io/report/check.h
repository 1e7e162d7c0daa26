// Regression checks of a result.json against a baseline file (`hinfdob check`).
//
// BASE.json:
//   {"hinfdob_baseline": 1,
//    "metrics": {"<metric>": {"min": a, "max": b, "reference": r, "abs_tol": t, "rel_tol": q}, ...}}
// A metric is a dotted path into result.json from the table KnownMetrics();
// each bound object needs min and/or max, or reference with abs_tol and/or
// rel_tol (|value - reference| <= abs_tol + rel_tol |reference|).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hinfdob::io {

struct MetricInfo {
  std::string path;         ///< dotted path into result.json
  bool null_is_infinite;    ///< null in result.json means +inf (no crossing: margin unbounded)
  bool higher_is_better;    ///< for --write-baseline's default bound
  std::string description;
};
const std::vector<MetricInfo>& KnownMetrics();

struct Bound {
  std::string metric;
  bool has_min = false, has_max = false, has_ref = false;
  double min = 0, max = 0, reference = 0, abs_tol = 0, rel_tol = 0;
};

/// Parses a baseline document; InputError naming the JSON path on any problem.
std::vector<Bound> ParseBaseline(const nlohmann::json& doc, const std::string& source);

struct CheckRow {
  std::string metric, value, bound;
  bool ok = false;
};
/// Evaluates every bound on `result`; a metric missing from the result fails.
std::vector<CheckRow> CheckResult(const nlohmann::json& result, const std::vector<Bound>& bounds);
/// The printed table.
std::string FormatCheckTable(const std::vector<CheckRow>& rows);

/// A baseline from a result with default tolerances (DefaultBound in check.cpp):
/// margins may fall by 5 deg / 1 dB / 10-20%, gamma may grow 1%, bandwidths fall
/// 10%, the n -> d_hat peak grow 1 dB, the spectral radius go halfway to 1.
nlohmann::json WriteBaselineJson(const nlohmann::json& result);

}  // namespace hinfdob::io
