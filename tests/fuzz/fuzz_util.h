// Shared by the fuzz harnesses: the input as text, and how a harness reports a
// finding (a broken contract that is not a crash: it aborts, so libFuzzer and
// the regression driver both stop on it with the message).
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace hinfdob::fuzz {

inline std::string Text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

[[noreturn]] inline void Finding(const std::string& what) {
  std::fprintf(stderr, "FUZZ FINDING: %s\n", what.c_str());
  std::abort();
}

/// An error message must be one line naming where (a path or file:line).
inline void CheckOneLine(const std::string& msg) {
  if (msg.empty() || msg.find('\n') != std::string::npos) Finding("error message is not one line: " + msg);
}

}  // namespace hinfdob::fuzz
