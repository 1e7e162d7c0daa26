// Strict JSON reading with error messages that name the JSON path.
#pragma once

#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hinfdob::io {

/// `text` as one printable line: control characters escaped (\n, \t, \xHH),
/// at most kMaxMessageChars characters (then "..."). Keys, paths and file names
/// come from the user and may hold anything.
std::string OneLine(const std::string& text);
constexpr size_t kMaxMessageChars = 400;

/// Bad input: one line, "<path>: <what is wrong>". Commands exit with status 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(OneLine(what)) {}
};

/// "plant.zpk" + "poles" -> "plant.zpk.poles"; + index 3 -> "plant.zpk.poles[3]".
std::string JoinPath(const std::string& parent, const std::string& key);
std::string IndexPath(const std::string& parent, size_t index);

[[noreturn]] void Fail(const std::string& path, const std::string& what);

/// Closest candidate by edit distance, or "" when none is close (distance <= max(1, |key|/3)).
std::string ClosestName(const std::string& key, const std::vector<std::string>& candidates);

/// Fails on any key of `obj` not in `allowed` (with "did you mean") and on any of
/// `required` missing. `obj` must be an object (else fails with its type).
void CheckKeys(const nlohmann::json& obj, const std::string& path, const std::vector<std::string>& allowed,
               const std::vector<std::string>& required);

/// Typed, checked accessors. Numbers must be finite.
double GetNumber(const nlohmann::json& v, const std::string& path);
int GetInt(const nlohmann::json& v, const std::string& path);
bool GetBool(const nlohmann::json& v, const std::string& path);
std::string GetString(const nlohmann::json& v, const std::string& path);
const nlohmann::json& GetArray(const nlohmann::json& v, const std::string& path);
const nlohmann::json& GetObject(const nlohmann::json& v, const std::string& path);

/// v as a JSON number, or null when it is not finite (JSON has no inf/nan:
/// result.json writes an unbounded margin, a missing bandwidth as null).
nlohmann::json FiniteOrNull(double v);

/// A JSON type name for messages ("number", "string", "array", ...).
std::string TypeName(const nlohmann::json& v);

/// Limits of every JSON input, checked while parsing. A spec is 6 levels deep
/// and a result.json 8; 64 leaves room and keeps every later recursive copy
/// or dump shallow. 64 MiB is far above any spec or result (the example's
/// result.json is ~40 KB) and below what would strain memory as a DOM.
constexpr int kMaxJsonDepth = 64;
constexpr size_t kMaxJsonBytes = 64u << 20;

/// Parses text strictly: syntax errors become "<source>:<line>:<col>: <what>",
/// duplicate keys in an object are errors (nlohmann would keep the last silently).
nlohmann::json ParseJsonText(const std::string& text, const std::string& source);
/// Reads and parses a file; errors name the file.
nlohmann::json ParseJsonFile(const std::string& path, std::string* raw_text = nullptr);

}  // namespace hinfdob::io
