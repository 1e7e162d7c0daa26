// SDPA sparse format (.dat-s) reader and writer.
#pragma once

#include <stdexcept>
#include <string>

#include "lmi/sdp_problem.h"

namespace hinfdob::lmi {

/// Malformed input: the message is "<source>:<line>: <what>".
class SdpaFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses SDPA sparse text: leading comment lines (starting with '"' or '*'),
/// m, the number of blocks, the block sizes, c (the separators , ( ) { } are
/// allowed there, as SDPA does), then one "matno blkno i j value" per line.
/// Strict: wrong counts, indices out of range, off-diagonal entries in diagonal
/// blocks, duplicate entries, non-numbers and non-finite values are errors.
SdpProblem ParseSdpa(const std::string& text, const std::string& source);
SdpProblem ReadSdpaFile(const std::string& path);

/// Writes in SDPA sparse format, values with "%.17g" (round-trip exact).
std::string FormatSdpa(const SdpProblem& p, const std::string& comment = "");
void WriteSdpaFile(const SdpProblem& p, const std::string& path, const std::string& comment = "");

}  // namespace hinfdob::lmi
