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

Eigen::MatrixXcd FrequencyEvaluator::operator()(Complex z) const {
  const auto n = H_.rows();
  Eigen::MatrixXcd g = sys_.D.cast<Complex>();
  if (n == 0) return g;
  // Gaussian elimination on the Hessenberg matrix M = zI - H: only the subdiagonal
  // entry below each pivot needs eliminating.
  Eigen::MatrixXcd M = -H_.cast<Complex>();
  M.diagonal().array() += z;
  Eigen::MatrixXcd X = QB_.cast<Complex>();
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    if (std::abs(M(k + 1, k)) > std::abs(M(k, k))) {
      M.row(k).segment(k, n - k).swap(M.row(k + 1).segment(k, n - k));
      X.row(k).swap(X.row(k + 1));
    }
    if (M(k + 1, k) == Complex(0.0)) continue;
    const Complex l = M(k + 1, k) / M(k, k);
    M.row(k + 1).segment(k, n - k) -= l * M.row(k).segment(k, n - k);
    X.row(k + 1) -= l * X.row(k);
  }
  // Back substitution on the upper triangular factor.
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    if (k + 1 < n) X.row(k) -= M.row(k).segment(k + 1, n - k - 1) * X.bottomRows(n - k - 1);
    X.row(k) /= M(k, k);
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
