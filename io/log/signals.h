// Signals of a flight log brought to the design's sample time: a ULog field
// ("topic.field", "topic.field[i]", "topic:multi_id.field[i]") or a CSV column,
// with its time in seconds; then low-passed (a moving average over one Ts when
// the log is faster) and linearly interpolated at k Ts, gaps reported.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace hinfdob::io {

struct LogSignal {
  std::string name;
  std::vector<double> t, v;  ///< seconds (increasing), values
};

/// One log read once, signals taken from it by name.
class FlightLog {
 public:
  explicit FlightLog(const std::string& path);
  /// Errors (exit 2) name the signal, or the line (CSV) or message offset (ULog)
  /// where the time runs backwards.
  LogSignal Signal(const std::string& name) const;

 private:
  std::string path_;
  bool csv_ = false;
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

/// A gap: consecutive samples further apart than kGapFactor times the median interval.
inline constexpr double kGapFactor = 5.0;
struct Resampled {
  std::vector<double> v;     ///< at t0 + k ts
  double source_dt = 0.0;    ///< the signal's median sample interval
  bool averaged = false;     ///< moving average over ts applied (source faster than ts)
  int gaps = 0;
  double longest_gap_s = 0.0;
};
/// On [t0, t1] at ts.
Resampled Resample(const LogSignal& s, double t0, double t1, double ts);

}  // namespace hinfdob::io
