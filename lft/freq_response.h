// Frequency response of discrete state-space models.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "lft/polynomial.h"
#include "lft/state_space.h"

namespace hinfdob::lft {

/// G(z) = D + C (zI - A)^-1 B at one complex point (LU of zI - A, O(n^3)).
Eigen::MatrixXcd FrequencyResponse(const StateSpace& sys, Complex z);

/// Evaluates G at many points in O(n^2 (m + p)) each: A is reduced once to upper
/// Hessenberg form H = Q^T A Q, then each (zI - H) X = Q^T B is solved by Gaussian
/// elimination along the subdiagonal (partial pivoting between adjacent rows).
class FrequencyEvaluator {
 public:
  explicit FrequencyEvaluator(const StateSpace& sys);
  /// G(z). Returns entries of +-inf/nan if z is a pole to working precision.
  Eigen::MatrixXcd operator()(Complex z) const;
  /// G(e^{j w Ts}) with w in rad/s.
  Eigen::MatrixXcd AtFrequency(double w_rad_s) const;
  /// Largest singular value of G(e^{j theta}), theta in rad/sample.
  double MaxSingularValue(double theta) const;
  const StateSpace& system() const { return sys_; }

 private:
  StateSpace sys_;
  Eigen::MatrixXd H_;   // Hessenberg form of A
  Eigen::MatrixXd QB_;  // Q^T B
  Eigen::MatrixXd CQ_;  // C Q
};

/// w (rad/s) log-spaced from w_min to w_max inclusive.
std::vector<double> LogGrid(double w_min, double w_max, int points);

/// Largest singular value of a complex matrix.
double MaxSingularValue(const Eigen::MatrixXcd& g);

}  // namespace hinfdob::lft
