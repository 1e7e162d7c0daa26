#include "lmi/sizing.h"

#include <cmath>
#include <cstdio>

namespace hinfdob::lmi {

double EstimateSolverBytes(const SdpProblem& p) {
  double entries = 0, structure = 0;
  for (const auto& f : p.F) entries += static_cast<double>(f.size());
  for (const auto& bs : p.structure) {
    for (const auto& t : bs.terms) structure += static_cast<double>(t.L.size() + t.R.size());
    for (const auto& sc : bs.scalars) structure += static_cast<double>(sc.M.size());
  }
  return EstimateSolverBytes(p.num_vars(), p.block_sizes, entries) + 8 * structure;
}

namespace {

// Per entry of the m x m Newton matrix: 4 dense copies of 8 bytes (ours, the
// scaled one, the two factorizations), Ipopt's triplets and KKT copies and
// MUMPS's dense factor with its workspace: 80 bytes, the measured peak per
// entry rounded up (docs/benchmarks.md, "Memory estimate").
constexpr double kNewtonBytesPerEntry = 80;
// Of those, the primal-dual phase holds its dense copies (M, the scaled M, its
// factor and the oracle's work): 32 bytes.
constexpr double kPrimalDualBytesPerEntry = 32;
constexpr double kBlockCopies = 10;
constexpr double kBytesPerSparseEntry = 2 * sizeof(SdpEntry);  // the problem and its boxed copy

// Sum over blocks of n^2 (dense) or n (diagonal): the doubles of one block-diagonal matrix.
double BlockEntries(const std::vector<int>& block_sizes) {
  double blocks = 0;
  for (int b : block_sizes) {
    const double n = std::abs(static_cast<double>(b));
    blocks += b < 0 ? n : n * n;
  }
  return blocks;
}

}  // namespace

double EstimateSolverBytes(double num_vars, const std::vector<int>& block_sizes, double entries) {
  const double m = num_vars + 1.0;  // + phase I's t
  return kNewtonBytesPerEntry * m * m + kBlockCopies * 8 * BlockEntries(block_sizes) + kBytesPerSparseEntry * entries;
}

bool LeastSquaresFitsEstimate(const SdpProblem& p) {
  double rows = 0;
  for (int b = 0; b < p.num_blocks(); ++b) rows += static_cast<double>(p.SvecDim(b));
  const double m = p.num_vars();
  return 8.0 * rows * m <= (kNewtonBytesPerEntry - kPrimalDualBytesPerEntry) * m * m +
                               kBlockCopies * 8 * BlockEntries(p.block_sizes);
}

std::string FormatBytes(double bytes) {
  char b[64];
  if (bytes >= 1024.0 * 1024 * 1024)
    std::snprintf(b, sizeof b, "%.1f GiB", bytes / (1024.0 * 1024 * 1024));
  else
    std::snprintf(b, sizeof b, "%.1f MiB", bytes / (1024.0 * 1024));
  return b;
}

}  // namespace hinfdob::lmi
