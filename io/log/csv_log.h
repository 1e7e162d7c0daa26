// A CSV flight log: a header row of column names, then numbers. The time is a
// column named time_s or t (seconds) or timestamp (microseconds).
#pragma once

#include <string>
#include <vector>

namespace hinfdob::io {

struct CsvLog {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< rows[k][column]
  int time_column = -1;                   ///< -1: none of time_s, t, timestamp
  double time_scale = 1.0;                ///< to seconds (1e-6 for timestamp)
};

/// Reads the file: every row has as many fields as the header, every field is a
/// number (empty: NaN, a gap), and the time never runs backwards; errors are
/// InputError "<path>: line N: <what>" (exit 2). At most kMaxCsvBytes.
inline constexpr size_t kMaxCsvBytes = size_t{1} << 30;
CsvLog ReadCsvLog(const std::string& path);

}  // namespace hinfdob::io
