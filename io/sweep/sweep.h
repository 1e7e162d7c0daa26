// Weight sweeps (`hinfdob sweep`): one full, verified synthesis per grid point,
// run in parallel in forked worker processes, one JSON line per point.
//
// GRID.json:
//   {"parameters": [
//      {"path": "weights.noise.tf.num", "mode": "scale", "log_range": [0.25, 4, 5]},
//      {"path": "weights.disturbance.tf.den[1]", "values": [-0.999, -0.998]}]}
// path: a dotted path into the spec with [i] indices; mode "set" (default)
// replaces the number there, "scale" multiplies it (every number of an array).
// Values: "values" (a list), "log_range" [lo, hi, count] or "linear_range"
// [lo, hi, count]. The grid is the Cartesian product, the first parameter
// varying slowest; point indices are 0-based in that order.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/report/plot.h"

namespace hinfdob::io {

struct SweepParameter {
  std::string path;
  bool scale = false;
  std::vector<double> values;
};

/// The most points a grid may have (each is a synthesis of ~1 s).
constexpr size_t kMaxSweepPoints = 1000000;

struct SweepGrid {
  std::vector<SweepParameter> parameters;
  /// The number of points, the product of the parameters' counts (saturates at SIZE_MAX).
  size_t size() const;
  /// The parameter values of point `index` (one per parameter).
  std::vector<double> Point(size_t index) const;
};

/// Parses GRID.json; InputError naming the JSON path. Paths are checked against
/// `spec` (they must lead to a number, or to an array of numbers for "scale").
SweepGrid ParseGrid(const nlohmann::json& grid, const nlohmann::json& spec);

/// The spec of one point: `spec` with the grid values applied.
nlohmann::json ApplyPoint(const nlohmann::json& spec, const SweepGrid& grid, size_t index);

/// One line of sweep.jsonl: {"index", "params", "status", ...}. status "ok" carries
/// gamma, bandwidths, noise peak, margins and time; "failed" / "bad_spec" a reason.
nlohmann::json RunPoint(const nlohmann::json& spec, const SweepGrid& grid, size_t index);

struct SweepOptions {
  int threads = 0;          ///< parallel workers; 0: all cores
  int shard = 1, shards = 1;  ///< run only indices with index % shards == shard - 1
  std::function<void(size_t done, size_t total)> progress;  ///< called in the calling thread
};

/// Runs the points of this shard on a pool of worker processes (forked once each;
/// see sweep.cpp for why not threads); returns the lines in index order. A point
/// whose worker dies is returned as "failed" with the reason.
std::vector<nlohmann::json> RunSweep(const nlohmann::json& spec, const SweepGrid& grid, const SweepOptions& o);

/// Indices (into `lines`) of the "ok" points on the Pareto front of maximum
/// d -> d_hat bandwidth and minimum n -> d_hat peak.
std::vector<size_t> ParetoFront(const std::vector<nlohmann::json>& lines);

/// The points' label: "#index: value" for one swept parameter, "#index: name
/// value, name value" (the last part of each path) for several.
std::string PointLabel(const nlohmann::json& params);

/// The Pareto figure: noise peak (x) against bandwidth (y) for the "ok" points,
/// the front joined and marked apart from the others, each point labelled.
/// Returns the number of points in it (0: no figure).
int ParetoFigure(const std::vector<nlohmann::json>& lines, const std::vector<size_t>& front, Figure* fig);

/// pareto.svg: noise peak (x) against bandwidth (y) for the "ok" points, the
/// front joined and marked apart from the others. Returns the number of points
/// plotted; writes nothing when there are none.
int WriteParetoSvg(const std::vector<nlohmann::json>& lines, const std::vector<size_t>& front, const std::string& path);

}  // namespace hinfdob::io
