#include "io/log/ulog.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <functional>

#include "io/format/json_path.h"

namespace hinfdob::io {

namespace {

constexpr uint8_t kMagic[7] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
constexpr size_t kHeaderBytes = 16, kMessageHeaderBytes = 3;
constexpr int kMaxNesting = 8, kMaxFields = 1024, kMaxArray = 65535;

int TypeSize(const std::string& t) {
  if (t == "int8_t" || t == "uint8_t" || t == "bool" || t == "char") return 1;
  if (t == "int16_t" || t == "uint16_t") return 2;
  if (t == "int32_t" || t == "uint32_t" || t == "float") return 4;
  if (t == "int64_t" || t == "uint64_t" || t == "double") return 8;
  return 0;  // a nested format (or unknown)
}

// a name from the log, quoted (InputError makes the message one printable line)
std::string Escape(const std::string& s) { return "'" + s.substr(0, 80) + "'"; }

template <class T>
T Get(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);  // ULog is little-endian, as every host we build for
  return v;
}

class Reader {
 public:
  Reader(const std::vector<uint8_t>& b, std::string source) : b_(b), source_(std::move(source)) {}

  [[noreturn]] void Fail(uint64_t offset, const std::string& what) const {
    throw InputError(source_ + ": offset " + std::to_string(offset) + ": " + what);
  }

  UlogLog Read() {
    UlogLog log;
    if (b_.size() > kMaxUlogBytes) Fail(0, "the log is larger than 2 GiB (the limit)");
    if (b_.size() < kHeaderBytes || std::memcmp(b_.data(), kMagic, sizeof kMagic) != 0)
      Fail(0, "not a ULog file (no 'ULog' header)");
    log.version = b_[7];
    log.start_us = Get<uint64_t>(&b_[8]);
    std::vector<uint64_t> appended;
    std::map<uint16_t, size_t> subscription;  // msg_id -> topic
    std::map<std::string, std::string> raw_formats;
    size_t pos = kHeaderBytes;
    bool first = true;
    size_t next_append = 0;
    int unknown_data = 0;
    while (pos < b_.size()) {
      if (next_append < appended.size() && pos + kMessageHeaderBytes > appended[next_append]) {
        pos = appended[next_append++];  // the appended data starts there (a partial message before it is dropped)
        continue;
      }
      if (pos + kMessageHeaderBytes > b_.size()) {
        log.warnings.push_back("truncated: " + std::to_string(b_.size() - pos) + " bytes after the last whole message at offset " +
                               std::to_string(pos) + " are not read");
        break;
      }
      const uint16_t size = Get<uint16_t>(&b_[pos]);
      const char type = static_cast<char>(b_[pos + 2]);
      const size_t body = pos + kMessageHeaderBytes, end = body + size;
      if (next_append < appended.size() && end > appended[next_append]) {
        pos = appended[next_append++];  // a partial message before the appended data is dropped
        continue;
      }
      if (end > b_.size()) {
        log.warnings.push_back("truncated: the last message at offset " + std::to_string(pos) + " (type '" +
                               std::string(1, type) + "', " + std::to_string(size) + " bytes) runs past the end of the file; read up to it");
        break;
      }
      const uint8_t* p = &b_[body];
      auto need = [&](size_t n, const char* what) {
        if (size < n) Fail(pos, std::string("a '") + type + "' message of " + std::to_string(size) + " bytes is too short for its " + what);
      };
      auto text = [&](size_t from, size_t n) { return std::string(reinterpret_cast<const char*>(p + from), n); };
      switch (type) {
        case 'B': {
          if (!first) Fail(pos, "a flag-bits message after the first message");
          need(40, "flags");
          const uint8_t* incompat = p + 8;
          if (incompat[0] & ~1u) Fail(pos + 11, "unknown incompatible flag bits: this reader cannot read the log");
          for (int i = 1; i < 8; ++i)
            if (incompat[i]) Fail(pos + 11 + i, "unknown incompatible flag bits: this reader cannot read the log");
          if (incompat[0] & 1u)
            for (int i = 0; i < 3; ++i) {
              const uint64_t off = Get<uint64_t>(p + 16 + 8 * i);
              if (off == 0) continue;
              if (off < end || off > b_.size()) Fail(pos + 19 + 8 * i, "appended-data offset " + std::to_string(off) + " is outside the log");
              appended.push_back(off);
            }
          std::sort(appended.begin(), appended.end());
          break;
        }
        case 'F': {
          const std::string f = text(0, size);
          const size_t colon = f.find(':');
          if (colon == std::string::npos || colon == 0) Fail(pos, "a format without 'name:'");
          raw_formats[f.substr(0, colon)] = f.substr(colon + 1);
          break;
        }
        case 'I':
        case 'M':
        case 'P':
        case 'Q': {
          const size_t skip = (type == 'M' || type == 'Q') ? 1 : 0;
          need(skip + 1, "key length");
          const size_t klen = p[skip];
          need(skip + 1 + klen, "key");
          const std::string key = text(skip + 1, klen);
          const size_t sp = key.find(' ');
          if (sp == std::string::npos) Fail(pos, "a key without 'type name': " + Escape(key));
          const std::string kt = key.substr(0, sp), name = key.substr(sp + 1);
          const size_t voff = skip + 1 + klen, vlen = size - voff;
          if (kt.rfind("char[", 0) == 0) {
            if (type == 'I' || type == 'M') log.info[name] += text(voff, vlen);
          } else {
            const int ts = TypeSize(kt);
            if (ts == 0 || static_cast<size_t>(ts) != vlen) Fail(pos, "key " + Escape(key) + ": value of " + std::to_string(vlen) + " bytes");
            const double v = Numeric(kt, p + voff);
            if (type == 'P' || type == 'Q') {
              if (type == 'P') log.parameters[name] = v;
            } else {
              log.info[name] = std::to_string(v);
            }
          }
          break;
        }
        case 'A': {
          need(3, "multi id and message id");
          const uint8_t multi = p[0];
          const uint16_t id = Get<uint16_t>(p + 1);
          const std::string name = text(3, size - 3);
          auto it = raw_formats.find(name);
          if (it == raw_formats.end()) Fail(pos, "subscription to " + Escape(name) + ", which has no format");
          const UlogFormat& f = Resolve(name, raw_formats, pos);
          UlogTopic t;
          t.name = name;
          t.multi_id = multi;
          t.format = &f;
          subscription[id] = log.topics.size();
          log.topics.push_back(std::move(t));
          break;
        }
        case 'R': {
          need(2, "message id");
          subscription.erase(Get<uint16_t>(p));
          break;
        }
        case 'D': {
          need(2, "message id");
          auto it = subscription.find(Get<uint16_t>(p));
          if (it == subscription.end()) {
            ++unknown_data;
            break;
          }
          UlogTopic& t = log.topics[it->second];
          if (size - 2u < static_cast<size_t>(t.format->size))
            Fail(pos, "a record of " + t.name + " has " + std::to_string(size - 2) + " bytes, its format " +
                          std::to_string(t.format->size));
          if (t.records.empty()) t.first_offset = pos;
          t.records.emplace_back(p + 2, p + size);
          t.offsets.push_back(pos);
          break;
        }
        case 'L': {
          need(9, "level and timestamp");
          log.messages.push_back(std::to_string(static_cast<int>(p[0]) - '0') + ": " + text(9, size - 9));
          break;
        }
        case 'C': {
          need(11, "level, tag and timestamp");
          log.messages.push_back(std::to_string(static_cast<int>(p[0]) - '0') + ": " + text(11, size - 11));
          break;
        }
        case 'O': {
          need(2, "duration");
          ++log.dropouts;
          log.dropout_s += Get<uint16_t>(p) * 1e-3;
          break;
        }
        case 'S':
        default:
          break;  // sync markers and message types this reader does not use are skipped whole
      }
      first = false;
      pos = end;
    }
    if (unknown_data > 0)
      log.warnings.push_back(std::to_string(unknown_data) + " data messages of no subscription were skipped");
    log.formats = std::move(formats_);
    // topics point into log.formats
    for (UlogTopic& t : log.topics) t.format = &log.formats.at(t.name);
    return log;
  }

 private:
  static double Numeric(const std::string& t, const uint8_t* p) {
    if (t == "int8_t") return Get<int8_t>(p);
    if (t == "uint8_t" || t == "bool" || t == "char") return Get<uint8_t>(p);
    if (t == "int16_t") return Get<int16_t>(p);
    if (t == "uint16_t") return Get<uint16_t>(p);
    if (t == "int32_t") return Get<int32_t>(p);
    if (t == "uint32_t") return Get<uint32_t>(p);
    if (t == "int64_t") return static_cast<double>(Get<int64_t>(p));
    if (t == "uint64_t") return static_cast<double>(Get<uint64_t>(p));
    if (t == "float") return Get<float>(p);
    return Get<double>(p);
  }

  // The format `name` with nested types expanded (fields "a.b"), at most kMaxNesting deep.
  const UlogFormat& Resolve(const std::string& name, const std::map<std::string, std::string>& raw, size_t pos) {
    auto done = formats_.find(name);
    if (done != formats_.end()) return done->second;
    UlogFormat f;
    f.name = name;
    int size = 0;
    std::function<void(const std::string&, const std::string&, int)> expand = [&](const std::string& fmt,
                                                                                     const std::string& prefix, int depth) {
      if (depth > kMaxNesting) Fail(pos, "format " + Escape(name) + " nests deeper than " + std::to_string(kMaxNesting));
      auto it = raw.find(fmt);
      if (it == raw.end()) Fail(pos, "format " + Escape(name) + " uses type " + Escape(fmt) + ", which has no format");
      const std::string& body = it->second;
      std::vector<UlogField> fields;
      size_t at = 0;
      while (at < body.size()) {
        size_t semi = body.find(';', at);
        if (semi == std::string::npos) semi = body.size();
        const std::string item = body.substr(at, semi - at);
        at = semi + 1;
        if (item.empty()) continue;
        const size_t sp = item.find(' ');
        if (sp == std::string::npos) Fail(pos, "format " + Escape(fmt) + ": field " + Escape(item) + " has no name");
        UlogField fl;
        fl.type = item.substr(0, sp);
        fl.name = item.substr(sp + 1);
        const size_t br = fl.type.find('[');
        if (br != std::string::npos) {
          const size_t close = fl.type.find(']', br);
          if (close == std::string::npos) Fail(pos, "format " + Escape(fmt) + ": bad array type " + Escape(fl.type));
          const std::string count = fl.type.substr(br + 1, close - br - 1);
          if (count.empty() || count.size() > 5 || count.find_first_not_of("0123456789") != std::string::npos)
            Fail(pos, "format " + Escape(fmt) + ": bad array size in " + Escape(fl.type));
          fl.array = std::stoi(count);
          if (fl.array < 1 || fl.array > kMaxArray) Fail(pos, "format " + Escape(fmt) + ": array size out of range");
          fl.type = fl.type.substr(0, br);
        }
        fields.push_back(fl);
      }
      // the padding at the end of the top-level record is not logged
      if (depth == 0)
        while (!fields.empty() && fields.back().name.rfind("_padding", 0) == 0) fields.pop_back();
      for (const UlogField& fl : fields) {
        const int n = std::max(1, fl.array);
        const int ts = TypeSize(fl.type);
        if (ts > 0) {
          if (fl.name.rfind("_padding", 0) != 0) {
            UlogField out = fl;
            out.name = prefix + fl.name;
            out.offset = size;
            out.size = ts * n;
            if (static_cast<int>(f.fields.size()) >= kMaxFields) Fail(pos, "format " + Escape(name) + " has more than 1024 fields");
            f.fields.push_back(out);
          }
          size += ts * n;
        } else {
          for (int k = 0; k < n; ++k)
            expand(fl.type, prefix + fl.name + (fl.array ? "[" + std::to_string(k) + "]" : "") + ".", depth + 1);
        }
        if (size > 65535) Fail(pos, "format " + Escape(name) + " is larger than a message can be");
      }
    };
    expand(name, "", 0);
    f.size = size;
    return formats_[name] = f;
  }

  const std::vector<uint8_t>& b_;
  std::string source_;
  std::map<std::string, UlogFormat> formats_;
};

}  // namespace

UlogLog ParseUlog(const std::vector<uint8_t>& bytes, const std::string& source) { return Reader(bytes, source).Read(); }

UlogLog ReadUlogFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path + ": cannot open");
  const std::streamoff n = in.tellg();
  if (n < 0 || static_cast<uint64_t>(n) > kMaxUlogBytes) throw InputError(path + ": larger than 2 GiB (the limit)");
  std::vector<uint8_t> b(static_cast<size_t>(n));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(b.data()), n);
  return ParseUlog(b, path);
}

bool UlogValue(const UlogFormat& f, const std::vector<uint8_t>& record, const std::string& field, int index,
               double* value) {
  for (const UlogField& fl : f.fields) {
    if (fl.name != field) continue;
    const int n = std::max(1, fl.array), es = fl.size / n;
    if (index < 0 || index >= n || fl.offset + (index + 1) * es > static_cast<int>(record.size())) return false;
    const uint8_t* p = record.data() + fl.offset + index * es;
    if (fl.type == "int8_t") *value = Get<int8_t>(p);
    else if (fl.type == "uint8_t" || fl.type == "bool") *value = Get<uint8_t>(p);
    else if (fl.type == "int16_t") *value = Get<int16_t>(p);
    else if (fl.type == "uint16_t") *value = Get<uint16_t>(p);
    else if (fl.type == "int32_t") *value = Get<int32_t>(p);
    else if (fl.type == "uint32_t") *value = Get<uint32_t>(p);
    else if (fl.type == "int64_t") *value = static_cast<double>(Get<int64_t>(p));
    else if (fl.type == "uint64_t") *value = static_cast<double>(Get<uint64_t>(p));
    else if (fl.type == "float") *value = Get<float>(p);
    else if (fl.type == "double") *value = Get<double>(p);
    else return false;
    return true;
  }
  return false;
}

}  // namespace hinfdob::io
