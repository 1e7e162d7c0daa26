#include "io/format/json_path.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace hinfdob::io {

using nlohmann::json;

std::string OneLine(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (out.size() >= kMaxMessageChars) {
      out += "...";
      break;
    }
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string JoinPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string IndexPath(const std::string& parent, size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

void Fail(const std::string& path, const std::string& what) {
  throw InputError((path.empty() ? std::string("(root)") : path) + ": " + what);
}

namespace {
// Optimal-string-alignment distance: insertions, deletions, substitutions and
// transpositions of adjacent characters ("zkp" -> "zpk" is 1), case-insensitive.
size_t EditDistance(const std::string& a, const std::string& b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (size_t j = 0; j <= m; ++j) d[0][j] = j;
  auto eq = [](char x, char y) { return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y)); };
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (eq(a[i - 1], b[j - 1]) ? 0 : 1)});
      if (i > 1 && j > 1 && eq(a[i - 1], b[j - 2]) && eq(a[i - 2], b[j - 1]))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}
}  // namespace

std::string ClosestName(const std::string& key, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::max<size_t>(1, key.size() / 3) + 1;
  for (const auto& c : candidates) {
    const size_t d = EditDistance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string TypeName(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "boolean";
    case json::value_t::string: return "string";
    case json::value_t::array: return "array";
    case json::value_t::object: return "object";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "number";
    default: return "value";
  }
}

const json& GetObject(const json& v, const std::string& path) {
  if (!v.is_object()) Fail(path, "expected an object, got " + TypeName(v));
  return v;
}

const json& GetArray(const json& v, const std::string& path) {
  if (!v.is_array()) Fail(path, "expected an array, got " + TypeName(v));
  return v;
}

void CheckKeys(const json& obj, const std::string& path, const std::vector<std::string>& allowed,
               const std::vector<std::string>& required) {
  GetObject(obj, path);
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) != allowed.end()) continue;
    std::string msg = "unknown key '" + it.key() + "'";
    const std::string near = ClosestName(it.key(), allowed);
    if (!near.empty()) msg += " (did you mean '" + near + "'?)";
    Fail(path, msg);
  }
  for (const auto& r : required)
    if (!obj.contains(r)) Fail(path, "missing required key '" + r + "'");
}

double GetNumber(const json& v, const std::string& path) {
  if (!v.is_number()) Fail(path, "expected a number, got " + TypeName(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) Fail(path, "number is not finite");
  return d;
}

int GetInt(const json& v, const std::string& path) {
  if (!v.is_number_integer()) Fail(path, "expected an integer, got " + TypeName(v));
  const auto i = v.get<long long>();
  if (i < -2147483647LL || i > 2147483647LL) Fail(path, "integer out of range");
  return static_cast<int>(i);
}

bool GetBool(const json& v, const std::string& path) {
  if (!v.is_boolean()) Fail(path, "expected true or false, got " + TypeName(v));
  return v.get<bool>();
}

std::string GetString(const json& v, const std::string& path) {
  if (!v.is_string()) Fail(path, "expected a string, got " + TypeName(v));
  return v.get<std::string>();
}

namespace {
struct TooDeep {};
}  // namespace

json ParseJsonText(const std::string& text, const std::string& source) {
  if (text.size() > kMaxJsonBytes)
    throw InputError(source + ": " + std::to_string(text.size()) + " bytes, above the limit of " +
                     std::to_string(kMaxJsonBytes) + " for a JSON input");
  // Track the keys of each open object to reject duplicates.
  std::vector<std::set<std::string>> open;
  std::vector<std::string> path;  // key path for the message
  std::string dup;
  bool too_deep = false;
  auto cb = [&](int depth, json::parse_event_t ev, json& parsed) {
    // Copying, dumping and comparing a json value recurse once per level: the
    // depth is bounded while parsing, before any of that happens. Throwing
    // from here leaves nlohmann's parser in a consistent state.
    if (depth > kMaxJsonDepth && !too_deep) {
      too_deep = true;
      throw TooDeep{};
    }
    switch (ev) {
      case json::parse_event_t::object_start: open.emplace_back(); break;
      case json::parse_event_t::object_end:
        if (!open.empty()) open.pop_back();
        break;
      case json::parse_event_t::key:
        if (!open.empty() && parsed.is_string()) {
          const std::string k = parsed.get<std::string>();
          if (!open.back().insert(k).second && dup.empty()) dup = k;
        }
        break;
      default: break;
    }
    return true;
  };
  json j;
  try {
    j = json::parse(text, cb, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const TooDeep&) {
    throw InputError(source + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                     " levels (the limit; a spec needs 6)");
  } catch (const json::parse_error& e) {
    size_t line = 1, col = 1;
    const size_t end = std::min<size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    for (size_t i = 0; i < end; ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = e.what();
    // nlohmann: "[json.exception.parse_error.101] parse error at line 3, column 5: syntax error ..."
    const auto p = what.find(": ");
    if (p != std::string::npos) what = what.substr(p + 2);
    throw InputError(source + ":" + std::to_string(line) + ":" + std::to_string(col) + ": invalid JSON: " +
                     what);
  } catch (const json::exception& e) {
    // e.g. out_of_range.406 "number overflow parsing '1e400'": not finite
    std::string what = e.what();
    const auto p = what.find("] ");
    if (p != std::string::npos) what = what.substr(p + 2);
    throw InputError(source + ": invalid JSON: " + what + " (numbers must be finite)");
  }
  if (!dup.empty()) throw InputError(source + ": duplicate key '" + dup + "' in one object");
  return j;
}

json ParseJsonFile(const std::string& path, std::string* raw_text) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a JSON file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  // Read at most one byte past the limit: a huge file (or /dev/zero) is refused
  // without being read whole.
  std::string text;
  char chunk[1 << 16];
  while (text.size() <= kMaxJsonBytes && in.read(chunk, sizeof chunk).gcount() > 0)
    text.append(chunk, static_cast<size_t>(in.gcount()));
  if (text.size() > kMaxJsonBytes)
    throw InputError(path + ": larger than the limit of " + std::to_string(kMaxJsonBytes) + " bytes for a JSON input");
  if (raw_text) *raw_text = text;
  return ParseJsonText(text, path);
}

nlohmann::json FiniteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace hinfdob::io
