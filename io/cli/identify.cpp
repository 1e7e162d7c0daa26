// hinfdob identify LOG --list: what a flight log holds (ULog topics and fields
// with their data points, or a CSV's columns and rows).
#include "io/cli/commands.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/log/csv_log.h"
#include "io/log/ulog.h"

namespace hinfdob::cli {

namespace {
bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

int RunIdentifyList(const std::string& log_path, bool as_json) {
  using nlohmann::json;
  json j;
  if (EndsWith(log_path, ".csv")) {
    const io::CsvLog c = io::ReadCsvLog(log_path);
    j = {{"format", "csv"},
         {"columns", c.columns},
         {"rows", c.rows.size()},
         {"time_column", c.time_column >= 0 ? json(c.columns[static_cast<size_t>(c.time_column)]) : json(nullptr)}};
    if (!as_json) {
      std::printf("CSV log %s: %zu rows, time %s\n", log_path.c_str(), c.rows.size(),
                  c.time_column >= 0 ? c.columns[static_cast<size_t>(c.time_column)].c_str() : "(no time column)");
      for (const std::string& col : c.columns) std::printf("  %s\n", col.c_str());
    }
  } else {
    const io::UlogLog u = io::ReadUlogFile(log_path);
    json topics = json::array();
    std::vector<size_t> order(u.topics.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return u.topics[a].name != u.topics[b].name ? u.topics[a].name < u.topics[b].name
                                                  : u.topics[a].multi_id < u.topics[b].multi_id;
    });
    for (size_t i : order) {
      const io::UlogTopic& t = u.topics[i];
      json fields = json::array();
      for (const io::UlogField& f : t.format->fields)
        fields.push_back({{"name", f.name}, {"type", f.type + (f.array ? "[" + std::to_string(f.array) + "]" : "")}});
      topics.push_back({{"name", t.name},
                        {"multi_id", t.multi_id},
                        {"message_size", t.format->size},
                        {"data_points", t.records.size()},
                        {"fields", fields}});
    }
    j = {{"format", "ulog"},
         {"version", u.version},
         {"topics", topics},
         {"dropouts", {{"count", u.dropouts}, {"total_s", u.dropout_s}}},
         {"info", u.info},
         {"parameters", u.parameters.size()},
         {"logged_messages", u.messages.size()},
         {"warnings", u.warnings}};
    if (!as_json) {
      std::printf("ULog %s (version %d): %zu subscriptions, %d dropouts (%.3g s), %zu parameters\n", log_path.c_str(),
                  u.version, u.topics.size(), u.dropouts, u.dropout_s, u.parameters.size());
      std::printf("%-40s %-10s %s\n", "name (multi id, message size in bytes)", "data points", "fields");
      for (size_t i : order) {
        const io::UlogTopic& t = u.topics[i];
        char head[128];
        std::snprintf(head, sizeof head, "%s (%d, %d)", t.name.c_str(), t.multi_id, t.format->size);
        std::string fl;
        for (const io::UlogField& f : t.format->fields) fl += (fl.empty() ? "" : " ") + f.name;
        std::printf("%-40s %-10zu %s\n", head, t.records.size(), fl.c_str());
      }
      for (const std::string& w : u.warnings) std::printf("warning: %s\n", w.c_str());
    }
  }
  if (as_json) std::cout << j.dump(2) << "\n";
  return kExitOk;
}

}  // namespace hinfdob::cli
