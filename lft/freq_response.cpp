#include "lft/freq_response.h"

#include <cmath>

namespace hinfdob::lft {

Eigen::MatrixXcd FrequencyResponse(const StateSpace& sys, Complex z) {
  const auto n = sys.order();
  Eigen::MatrixXcd g = sys.D.cast<Complex>();
  if (n == 0) return g;
  Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(n, n) - sys.A.cast<Complex>();
  g += sys.C.cast<Complex>() * M.partialPivLu().solve(sys.B.cast<Complex>());
  return g;
}

FrequencyEvaluator::FrequencyEvaluator(const StateSpace& sys) : sys_(sys) {
  const auto n = sys.order();
  if (n == 0) return;
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd(sys.A);
  H_ = hd.matrixH();
  const Eigen::MatrixXd Q = hd.matrixQ();
  QB_ = Q.transpose() * sys.B;
  CQ_ = sys.C * Q;
}

namespace {
// a / b without libgcc's __divdc3 (which rescales for overflow and handles
// inf/nan, 2 % of a synth run in the analysis): b is a pivot of zI - H, far
// from over- or underflow.
inline Complex Div(Complex a, Complex b) { return a * std::conj(b) / std::norm(b); }
}  // namespace

Eigen::MatrixXcd FrequencyEvaluator::operator()(Complex z) const {
  const auto n = H_.rows();
  Eigen::MatrixXcd g = sys_.D.cast<Complex>();
  if (n == 0) return g;
  // Gaussian elimination with partial pivoting on the Hessenberg matrix
  // M = zI - H: only the subdiagonal entry below each pivot needs eliminating.
  // Works on Mt = M^T, so that M's rows are contiguous columns (column-major),
  // and compares pivots by |.|^2 (no hypot).
  Eigen::MatrixXcd Mt = -H_.transpose().cast<Complex>();
  Mt.diagonal().array() += z;
  Eigen::MatrixXcd X = QB_.cast<Complex>();
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    const Eigen::Index len = n - k;
    if (std::norm(Mt(k, k + 1)) > std::norm(Mt(k, k))) {
      Mt.col(k).segment(k, len).swap(Mt.col(k + 1).segment(k, len));
      X.row(k).swap(X.row(k + 1));
    }
    if (Mt(k, k + 1) == Complex(0.0)) continue;
    const Complex l = Div(Mt(k, k + 1), Mt(k, k));
    Mt.col(k + 1).segment(k, len) -= l * Mt.col(k).segment(k, len);
    X.row(k + 1) -= l * X.row(k);
  }
  // Back substitution on the upper triangular factor (row k of M = column k of Mt).
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    if (k + 1 < n) X.row(k) -= Mt.col(k).segment(k + 1, n - k - 1).transpose() * X.bottomRows(n - k - 1);
    X.row(k) *= Div(Complex(1.0), Mt(k, k));
  }
  g += CQ_.cast<Complex>() * X;
  return g;
}

Eigen::MatrixXcd FrequencyEvaluator::AtFrequency(double w_rad_s) const {
  return (*this)(std::polar(1.0, w_rad_s * sys_.Ts));
}

double FrequencyEvaluator::MaxSingularValue(double theta) const {
  return lft::MaxSingularValue((*this)(std::polar(1.0, theta)));
}

double MaxSingularValue(const Eigen::MatrixXcd& g) {
  if (g.size() == 0) return 0.0;
  if (g.size() == 1) return std::abs(g(0, 0));
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(g);
  return svd.singularValues()(0);
}

std::vector<double> LogGrid(double w_min, double w_max, int points) {
  std::vector<double> w(points);
  const double a = std::log10(w_min), b = std::log10(w_max);
  for (int i = 0; i < points; ++i) w[i] = std::pow(10.0, points == 1 ? a : a + (b - a) * i / (points - 1));
  return w;
}

}  // namespace hinfdob::lft
