// Fuzzes the ULog reader: any byte string is a log (read, perhaps with
// warnings) or an InputError with one printable line; nothing else, no crash,
// and every record of a topic is at least its format's size.
#include <exception>
#include <vector>

#include "fuzz_util.h"
#include "io/format/json_path.h"
#include "io/log/ulog.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hinfdob;
  const std::vector<uint8_t> bytes(data, data + size);
  try {
    const io::UlogLog log = io::ParseUlog(bytes, "f.ulg");
    for (const io::UlogTopic& t : log.topics)
      for (const auto& r : t.records)
        if (r.size() < static_cast<size_t>(t.format->size)) fuzz::Finding("a record shorter than its format");
  } catch (const io::InputError& e) {
    fuzz::CheckOneLine(e.what());
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("bad ULog gave another error: ") + e.what());
  }
  return 0;
}
