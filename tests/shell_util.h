// A shell command's standard output, for tests and benchmarks that run tools
// (compilers, nm, objdump) on generated code.
#pragma once

#include <cctype>
#include <cstdio>
#include <string>

namespace hinfdob::testing {

inline std::string Capture(const std::string& cmd) {
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char b[4096];
    size_t n;
    while ((n = fread(b, 1, sizeof b, p)) > 0) out.append(b, n);
    pclose(p);
  }
  return out;
}

/// A generated header's macro prefix from its name (NAME_DOB_...).
inline std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace hinfdob::testing
