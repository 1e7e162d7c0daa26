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

double EstimateSolverBytes(double num_vars, const std::vector<int>& block_sizes, double entries) {
  // Per entry of the m x m Newton matrix: 4 dense copies of 8 bytes (ours, the
  // scaled one, the two factorizations), Ipopt's triplets and KKT copies and
  // MUMPS's dense factor with its workspace: 80 bytes, the measured peak per
  // entry rounded up (docs/benchmarks.md, "Memory estimate").
  constexpr double kNewtonBytesPerEntry = 80;
  constexpr double kBlockCopies = 10;
  constexpr double kBytesPerSparseEntry = 2 * sizeof(SdpEntry);  // the problem and its boxed copy
  const double m = num_vars + 1.0;  // + phase I's t
  double blocks = 0;
  for (int b : block_sizes) {
    const double n = std::abs(static_cast<double>(b));
    blocks += b < 0 ? n : n * n;
  }
  return kNewtonBytesPerEntry * m * m + kBlockCopies * 8 * blocks + kBytesPerSparseEntry * entries;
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
