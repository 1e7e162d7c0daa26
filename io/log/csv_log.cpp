#include "io/log/csv_log.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/format/json_path.h"

namespace hinfdob::io {

namespace {
std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  for (std::string& s : out) {
    const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    s = a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  }
  return out;
}
}  // namespace

CsvLog ReadCsvLog(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path + ": cannot open");
  if (static_cast<unsigned long long>(in.tellg()) > kMaxCsvBytes) throw InputError(path + ": larger than 1 GiB (the limit)");
  in.seekg(0);
  CsvLog log;
  std::string line;
  long n = 0;
  double last_t = -std::numeric_limits<double>::infinity();
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = Split(line);
    const std::string at = path + ": line " + std::to_string(n) + ": ";
    if (log.columns.empty()) {
      log.columns = f;
      for (size_t i = 0; i < f.size(); ++i) {
        if (f[i].empty()) throw InputError(at + "column " + std::to_string(i + 1) + " has no name");
        if (log.time_column < 0 && (f[i] == "time_s" || f[i] == "t" || f[i] == "timestamp")) {
          log.time_column = static_cast<int>(i);
          log.time_scale = f[i] == "timestamp" ? 1e-6 : 1.0;
        }
      }
      continue;
    }
    if (f.size() != log.columns.size())
      throw InputError(at + std::to_string(f.size()) + " fields, the header has " + std::to_string(log.columns.size()));
    std::vector<double> row(f.size());
    for (size_t i = 0; i < f.size(); ++i) {
      if (f[i].empty()) {
        row[i] = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      char* end = nullptr;
      errno = 0;
      row[i] = std::strtod(f[i].c_str(), &end);
      if (end == f[i].c_str() || *end != '\0' || !std::isfinite(row[i]))
        throw InputError(at + "column " + log.columns[i] + ": not a finite number: '" + f[i].substr(0, 40) + "'");
    }
    if (log.time_column >= 0) {
      const double t = row[log.time_column];
      if (std::isnan(t)) throw InputError(at + "no time (" + log.columns[log.time_column] + " is empty)");
      if (t < last_t) throw InputError(at + "the time runs backwards (" + std::to_string(t) + " after " + std::to_string(last_t) + ")");
      last_t = t;
    }
    log.rows.push_back(std::move(row));
  }
  if (log.columns.empty()) throw InputError(path + ": no header row");
  return log;
}

}  // namespace hinfdob::io
