#include "io/log/signals.h"

#include <algorithm>
#include <cmath>
#include <regex>

#include "io/format/json_path.h"
#include "io/log/csv_log.h"
#include "io/log/ulog.h"

namespace hinfdob::io {

struct FlightLog::Impl {
  CsvLog csv;
  UlogLog ulog;
};

FlightLog::FlightLog(const std::string& path) : path_(path) {
  auto impl = std::make_shared<Impl>();
  csv_ = path.size() >= 4 && path.compare(path.size() - 4, 4, ".csv") == 0;
  if (csv_)
    impl->csv = ReadCsvLog(path);
  else
    impl->ulog = ReadUlogFile(path);
  impl_ = impl;
}

LogSignal FlightLog::Signal(const std::string& name) const {
  LogSignal s;
  s.name = name;
  if (csv_) {
    const CsvLog& c = impl_->csv;
    if (c.time_column < 0) throw InputError(path_ + ": no time column (time_s, t or timestamp)");
    const auto it = std::find(c.columns.begin(), c.columns.end(), name);
    if (it == c.columns.end()) throw InputError(path_ + ": no column '" + name + "'");
    const size_t col = static_cast<size_t>(it - c.columns.begin());
    for (const auto& r : c.rows)
      if (!std::isnan(r[col])) {
        s.t.push_back(r[static_cast<size_t>(c.time_column)] * c.time_scale);
        s.v.push_back(r[col]);
      }
    return s;
  }
  static const std::regex re(R"(^([A-Za-z0-9_]+)(?::(\d+))?\.([A-Za-z0-9_.\[\]]+?)(?:\[(\d+)\])?$)");
  std::smatch m;
  if (!std::regex_match(name, m, re))
    throw InputError(path_ + ": signal '" + name + "': expected topic.field, topic.field[i] or topic:multi_id.field");
  const std::string topic = m[1], field = m[3];
  const int multi = m[2].matched ? std::stoi(m[2]) : 0, index = m[4].matched ? std::stoi(m[4]) : 0;
  const UlogTopic* t = nullptr;
  for (const UlogTopic& x : impl_->ulog.topics)
    if (x.name == topic && x.multi_id == multi && (!t || x.records.size() > t->records.size())) t = &x;
  if (!t) throw InputError(path_ + ": signal '" + name + "': no topic '" + topic + "' with multi id " + std::to_string(multi));
  double last = -1.0;
  for (size_t k = 0; k < t->records.size(); ++k) {
    double ts = 0, v = 0;
    if (!UlogValue(*t->format, t->records[k], "timestamp", 0, &ts))
      throw InputError(path_ + ": signal '" + name + "': topic has no timestamp");
    if (!UlogValue(*t->format, t->records[k], field, index, &v))
      throw InputError(path_ + ": signal '" + name + "': topic '" + topic + "' has no numeric field '" + field + "'" +
                       (m[4].matched ? " with index " + std::to_string(index) : ""));
    if (ts < last)
      throw InputError(path_ + ": offset " + std::to_string(t->offsets[k]) + ": the time of " + topic + " runs backwards");
    last = ts;
    s.t.push_back(ts * 1e-6);
    s.v.push_back(v);
  }
  return s;
}

Resampled Resample(const LogSignal& s, double t0, double t1, double ts) {
  Resampled r;
  const size_t n = s.t.size();
  if (n < 2) throw InputError("signal '" + s.name + "': fewer than 2 samples");
  std::vector<double> dt;
  for (size_t k = 1; k < n; ++k) dt.push_back(s.t[k] - s.t[k - 1]);
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  r.source_dt = sorted[sorted.size() / 2];
  for (double d : dt)
    if (d > kGapFactor * r.source_dt) ++r.gaps, r.longest_gap_s = std::max(r.longest_gap_s, d);
  // a faster log is averaged over one ts (a boxcar: its first null at 1/ts, twice Nyquist) before interpolation
  std::vector<double> v = s.v;
  r.averaged = r.source_dt < 0.5 * ts;
  if (r.averaged) {
    std::vector<double> prefix(n + 1, 0.0);
    for (size_t k = 0; k < n; ++k) prefix[k + 1] = prefix[k] + s.v[k];
    size_t lo = 0;
    for (size_t k = 0; k < n; ++k) {
      while (s.t[lo] < s.t[k] - ts) ++lo;
      v[k] = (prefix[k + 1] - prefix[lo]) / static_cast<double>(k + 1 - lo);
    }
  }
  const size_t N = static_cast<size_t>(std::floor((t1 - t0) / ts)) + 1;
  size_t j = 0;
  for (size_t k = 0; k < N; ++k) {
    const double t = t0 + k * ts;
    while (j + 2 < n && s.t[j + 1] < t) ++j;
    const double a = s.t[j], b = s.t[j + 1];
    const double f = b > a ? std::clamp((t - a) / (b - a), 0.0, 1.0) : 0.0;
    r.v.push_back(v[j] + f * (v[j + 1] - v[j]));
  }
  return r;
}

}  // namespace hinfdob::io
