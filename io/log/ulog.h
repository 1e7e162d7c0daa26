// PX4's ULog flight-log format (PX4 dev guide, "ULog File Format"), read as
// input from a vehicle: every size and offset is checked against the file.
// Read: the header and its flag bits, formats (nested types, arrays, the
// padding a record's end does not log), info, multi-info and parameter
// messages (default parameters too), add/remove subscription, data, logged
// strings (tagged too), sync and dropout messages, and appended data. A
// truncated log is read up to its last whole message, with a warning.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace hinfdob::io {

/// One field of a format: "float[3] xyz" is {type "float", array 3, name "xyz"}.
struct UlogField {
  std::string type, name;
  int array = 0;        ///< 0: a scalar; n: an array of n
  int offset = 0;       ///< bytes from the start of the record
  int size = 0;         ///< bytes of the whole field (all elements)
};

struct UlogFormat {
  std::string name;
  std::vector<UlogField> fields;  ///< nested types expanded into dotted names, padding dropped
  int size = 0;                   ///< bytes of a logged record (without trailing padding)
};

struct UlogTopic {
  std::string name;
  int multi_id = 0;
  const UlogFormat* format = nullptr;
  std::vector<std::vector<uint8_t>> records;  ///< each record's bytes (the timestamp first)
  std::vector<uint64_t> offsets;              ///< each record's message offset in the file (for errors)
  uint64_t first_offset = 0;                  ///< file offset of the first data message (for errors)
};

struct UlogLog {
  uint8_t version = 0;
  uint64_t start_us = 0;
  std::map<std::string, UlogFormat> formats;
  std::vector<UlogTopic> topics;       ///< in the order of their subscription
  std::map<std::string, std::string> info;  ///< info messages (string values; numbers printed)
  std::map<std::string, double> parameters;
  std::vector<std::string> messages;   ///< logged strings, "level: text"
  int dropouts = 0;
  double dropout_s = 0.0;
  std::vector<std::string> warnings;   ///< e.g. a truncated last message
};

/// Limits: a log of at most 2 GiB; a format of at most 1024 fields after
/// nesting, nested at most 8 deep; an array of at most 65535 elements (a
/// message's size is 16 bits anyway).
inline constexpr uint64_t kMaxUlogBytes = 2ull << 30;

/// Reads a ULog from bytes; `source` names it in errors (InputError
/// "<source>: offset N: <what>", exit 2).
UlogLog ParseUlog(const std::vector<uint8_t>& bytes, const std::string& source);
UlogLog ReadUlogFile(const std::string& path);

/// The value of a numeric field of one record (arrays: element `index`).
/// Returns false when the field or index does not exist or is not numeric.
bool UlogValue(const UlogFormat& f, const std::vector<uint8_t>& record, const std::string& field, int index,
               double* value);

}  // namespace hinfdob::io
