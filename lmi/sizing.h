// What a solve allocates, known before it allocates it.
#pragma once

#include <string>
#include <vector>

#include "lmi/sdp_problem.h"

namespace hinfdob::lmi {

/// An upper estimate of the bytes IpoptSdpSolver allocates for p: the dense
/// Newton matrix of the m variables in its copies (ours, the scaled one, the
/// Cholesky and LDL^T factors, Ipopt's triplets and MUMPS's factor), ten dense
/// copies of each block (slack, inverse, step, dual and work matrices) and the
/// sparse entries. Exact for no input; it is what decides before any
/// allocation whether a problem is refused (docs/design/sdp_solver.md).
double EstimateSolverBytes(const SdpProblem& p);
/// The same for a problem known by its shape only: m variables, the block
/// sizes (SDPA's sign convention) and the number of sparse entries.
double EstimateSolverBytes(double m, const std::vector<int>& block_sizes, double entries);
/// Whether the primal-dual phase's least-squares Newton system (B: Rows x m
/// doubles, Rows the dimension of p's symmetric blocks) fits in what
/// EstimateSolverBytes charges for the Newton matrix's copies that phase does
/// not hold (48 of the 80 bytes per entry) and for the blocks' copies.
bool LeastSquaresFitsEstimate(const SdpProblem& p);
/// "1.3 GiB", "96.5 MiB": for messages.
std::string FormatBytes(double bytes);

}  // namespace hinfdob::lmi
