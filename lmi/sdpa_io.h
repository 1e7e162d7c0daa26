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

/// Size limits of a problem read from a file, checked as soon as each count is
/// read (before anything is allocated from it). They bound what the reader and
/// the index arithmetic accept (every index and dimension fits an int); whether
/// the solver's dense storage fits in memory is decided by EstimateSolverBytes.
constexpr long kMaxSdpaVars = 1000000;      ///< m
constexpr long kMaxSdpaBlocks = 1000000;    ///< number of blocks
constexpr long kMaxSdpaBlockDim = 1000000;  ///< |size| of one block
constexpr long long kMaxSdpaTotalDim = 10000000;  ///< sum of |block sizes|
constexpr long kMaxSdpaEntries = 5000000;   ///< "matno blkno i j value" lines (SDPLIB's largest: ~1e5)
constexpr size_t kMaxSdpaBytes = 256u << 20; ///< file size (SDPLIB's largest file: ~10 MB)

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
