// The real modal (block-diagonal) realization generated code runs, and
// rounding to float32.
#pragma once

#include "lft/state_space.h"

namespace hinfdob::lft {

/// A realization for a step function. modal: A is block diagonal, states
/// [0, n_real) are 1x1 blocks (real poles), then n_pairs 2x2 blocks
/// [s w; -w s] (complex pairs), each state scaled so its input and output
/// couplings have equal norm. Rounding a modal A to float32 moves each pole by
/// about eps_f |pole| (no polynomial coefficients involved). Not modal: the
/// eigenvector basis was too ill-conditioned (kModalBasisMaxCond) and ss is the
/// balanced dense realization.
struct ModalRealization {
  StateSpace ss;
  bool modal = false;
  int n_real = 0, n_pairs = 0;
};
ModalRealization ModalForm(const StateSpace& sys);

/// Above this condition number of the eigenvector basis the modal form would
/// amplify rounding more than the balanced realization does.
inline constexpr double kModalBasisMaxCond = 1e8;

/// Every entry rounded to the nearest float32 (and held as a double).
Eigen::MatrixXd RoundToFloat32(Eigen::MatrixXd a);
StateSpace RoundToFloat32(const StateSpace& s);

}  // namespace hinfdob::lft
