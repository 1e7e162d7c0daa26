#include "lft/modal_form.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "lft/analysis.h"

namespace hinfdob::lft {

namespace {
using Eigen::MatrixXd;
}  // namespace

MatrixXd RoundToFloat32(MatrixXd a) {
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = static_cast<double>(static_cast<float>(a.data()[i]));
  return a;
}

StateSpace RoundToFloat32(const StateSpace& s) {
  return StateSpace(RoundToFloat32(s.A), RoundToFloat32(s.B), RoundToFloat32(s.C), RoundToFloat32(s.D), s.Ts);
}

ModalRealization ModalForm(const StateSpace& sys) {
  ModalRealization out;
  const int n = static_cast<int>(sys.order());
  if (n == 0) {
    out.ss = sys;
    out.modal = true;
    return out;
  }
  Eigen::EigenSolver<MatrixXd> es(sys.A);
  if (es.info() != Eigen::Success) {
    out.ss = Balance(sys);
    return out;
  }
  const auto& ev = es.eigenvalues();
  // Deterministic order: real poles first, then complex pairs (the +imag member
  // stands for the pair), each group by real part, then |imag|.
  std::vector<int> real_idx, pair_idx;
  for (int i = 0; i < n; ++i) {
    if (ev[i].imag() == 0.0) real_idx.push_back(i);
    else if (ev[i].imag() > 0.0) pair_idx.push_back(i);
  }
  auto by_value = [&](int a, int b) {
    if (ev[a].real() != ev[b].real()) return ev[a].real() < ev[b].real();
    return ev[a].imag() > ev[b].imag();
  };
  std::sort(real_idx.begin(), real_idx.end(), by_value);
  std::sort(pair_idx.begin(), pair_idx.end(), by_value);
  const int n_real = static_cast<int>(real_idx.size()), n_pairs = static_cast<int>(pair_idx.size());
  if (n_real + 2 * n_pairs != n) {
    out.ss = Balance(sys);
    return out;
  }
  MatrixXd T(n, n), Am = MatrixXd::Zero(n, n);
  std::vector<std::pair<int, int>> blocks;  // (start, size)
  int col = 0;
  for (int k : real_idx) {
    T.col(col) = es.eigenvectors().col(k).real().normalized();
    Am(col, col) = ev[k].real();
    blocks.push_back({col, 1});
    col += 1;
  }
  for (int k : pair_idx) {
    const Eigen::VectorXcd v = es.eigenvectors().col(k);
    const double nv = v.norm();
    T.col(col) = v.real() / nv;
    T.col(col + 1) = v.imag() / nv;
    Am(col, col) = Am(col + 1, col + 1) = ev[k].real();
    Am(col, col + 1) = ev[k].imag();
    Am(col + 1, col) = -ev[k].imag();
    blocks.push_back({col, 2});
    col += 2;
  }
  Eigen::JacobiSVD<MatrixXd> svd(T);
  const double cond = svd.singularValues()(0) / svd.singularValues()(n - 1);
  if (!(cond < kModalBasisMaxCond)) {
    out.ss = Balance(sys);
    return out;
  }
  Eigen::PartialPivLU<MatrixXd> lu(T);
  MatrixXd B = lu.solve(sys.B), C = sys.C * T;
  for (const auto& [s0, sz] : blocks) {
    const double nb = B.middleRows(s0, sz).norm(), nc = C.middleCols(s0, sz).norm();
    if (nb > 0 && nc > 0) {
      const double f = std::sqrt(nb / nc);  // x = f x~: B rows / f, C columns * f
      B.middleRows(s0, sz) /= f;
      C.middleCols(s0, sz) *= f;
    }
  }
  out.ss = StateSpace(Am, B, C, sys.D, sys.Ts);
  out.modal = true;
  out.n_real = n_real;
  out.n_pairs = n_pairs;
  return out;
}

}  // namespace hinfdob::lft
