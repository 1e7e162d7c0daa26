// Discrete-time state-space model x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k].
#pragma once

#include <Eigen/Dense>

namespace hinfdob::lft {

struct StateSpace {
  Eigen::MatrixXd A;  ///< n x n
  Eigen::MatrixXd B;  ///< n x m
  Eigen::MatrixXd C;  ///< p x n
  Eigen::MatrixXd D;  ///< p x m
  double Ts = 0.0;    ///< sample time in seconds (> 0)

  StateSpace() = default;
  /// Throws std::invalid_argument when the shapes disagree or Ts <= 0.
  StateSpace(Eigen::MatrixXd a, Eigen::MatrixXd b, Eigen::MatrixXd c, Eigen::MatrixXd d, double ts);

  /// A static gain (no states).
  static StateSpace Gain(const Eigen::MatrixXd& d, double ts);

  Eigen::Index order() const { return A.rows(); }
  Eigen::Index inputs() const { return D.cols(); }
  Eigen::Index outputs() const { return D.rows(); }

  /// Throws std::invalid_argument naming the offending sizes.
  void Validate() const;
  /// Every entry of A, B, C, D is finite.
  bool IsFinite() const;
};

/// Throws std::domain_error("<where>: the model has a non-finite entry") unless
/// sys.IsFinite(): the iterative algorithms of lft/ check this first, so none
/// of them can spin on inf or NaN.
void RequireFinite(const StateSpace& sys, const char* where);

/// The state transformation x = T x~: (T^-1 A T, T^-1 B, C T, D).
StateSpace SimilarityTransform(const StateSpace& sys, const Eigen::MatrixXd& T);

}  // namespace hinfdob::lft
