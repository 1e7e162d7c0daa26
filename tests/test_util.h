// Shared helpers for tests: random models and direct (independent) evaluations.
#pragma once

#include <cmath>
#include <complex>
#include <random>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "lft/state_space.h"

namespace hinfdob::testing {

/// c / (z - a): the first-order model of the closed-form tests.
inline lft::StateSpace FirstOrder(double a, double c, double ts) {
  return lft::StateSpace(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Ones(1, 1),
                         Eigen::MatrixXd::Constant(1, 1, c), Eigen::MatrixXd::Zero(1, 1), ts);
}

/// A random stable model of order n (poles of modulus <= rho), m inputs, p outputs:
/// A = V diag-blocks V^-1 with well-conditioned V, so its poles are known.
/// Entries uniform in [-1, 1].
inline Eigen::MatrixXd RandomMatrix(int r, int c, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = u(rng);
  return m;
}

inline lft::StateSpace RandomStable(int n, int m, int p, std::mt19937& rng, double rho = 0.97,
                                    double ts = 0.01) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), r(0.05, rho), th(0.05, 3.0);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  int i = 0;
  while (i < n) {
    if (i + 1 < n && u(rng) > 0.0) {
      const double rad = r(rng), ang = th(rng);
      J(i, i) = J(i + 1, i + 1) = rad * std::cos(ang);
      J(i, i + 1) = rad * std::sin(ang);
      J(i + 1, i) = -rad * std::sin(ang);
      i += 2;
    } else {
      J(i, i) = r(rng) * (u(rng) > 0 ? 1.0 : -1.0);
      i += 1;
    }
  }
  Eigen::MatrixXd V = Eigen::MatrixXd::Identity(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) V(a, b) += 0.3 * u(rng);
  Eigen::MatrixXd A = V * J * V.inverse();
  Eigen::MatrixXd B(n, m), C(p, n), D(p, m);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < m; ++b) B(a, b) = u(rng);
  for (int a = 0; a < p; ++a)
    for (int b = 0; b < n; ++b) C(a, b) = u(rng);
  for (int a = 0; a < p; ++a)
    for (int b = 0; b < m; ++b) D(a, b) = 0.3 * u(rng);
  return lft::StateSpace(A, B, C, D, ts);
}

/// G(z) by a dense LU solve: an evaluation independent of lft's Hessenberg path.
inline Eigen::MatrixXcd DirectEval(const lft::StateSpace& s, std::complex<double> z) {
  const auto n = s.order();
  Eigen::MatrixXcd g = s.D.cast<std::complex<double>>();
  if (n == 0) return g;
  Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(n, n) - s.A.cast<std::complex<double>>();
  return g + s.C.cast<std::complex<double>>() * M.fullPivLu().solve(s.B.cast<std::complex<double>>());
}

inline double MaxSv(const Eigen::MatrixXcd& g) {
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(g);
  return svd.singularValues()(0);
}

/// A matrix as the spec's row-major list of rows.
inline nlohmann::json JsonMatrix(const Eigen::MatrixXd& m) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    a.push_back(row);
  }
  return a;
}

}  // namespace hinfdob::testing
