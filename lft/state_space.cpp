#include "lft/state_space.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace hinfdob::lft {

StateSpace::StateSpace(Eigen::MatrixXd a, Eigen::MatrixXd b, Eigen::MatrixXd c, Eigen::MatrixXd d,
                       double ts)
    : A(std::move(a)), B(std::move(b)), C(std::move(c)), D(std::move(d)), Ts(ts) {
  Validate();
}

StateSpace StateSpace::Gain(const Eigen::MatrixXd& d, double ts) {
  return StateSpace(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, d.cols()), Eigen::MatrixXd(d.rows(), 0), d,
                    ts);
}

void StateSpace::Validate() const {
  const auto n = A.rows();
  if (A.cols() != n || B.rows() != n || C.cols() != n || D.rows() != C.rows() || D.cols() != B.cols()) {
    std::ostringstream os;
    os << "StateSpace: inconsistent shapes A " << A.rows() << "x" << A.cols() << ", B " << B.rows() << "x"
       << B.cols() << ", C " << C.rows() << "x" << C.cols() << ", D " << D.rows() << "x" << D.cols();
    throw std::invalid_argument(os.str());
  }
  if (!(Ts > 0.0) || !std::isfinite(Ts)) {
    std::ostringstream os;
    os << "StateSpace: sample time must be finite and > 0, got " << Ts;
    throw std::invalid_argument(os.str());
  }
}

bool StateSpace::IsFinite() const { return A.allFinite() && B.allFinite() && C.allFinite() && D.allFinite(); }

void RequireFinite(const StateSpace& sys, const char* where) {
  if (!sys.IsFinite()) throw std::domain_error(std::string(where) + ": the model has a non-finite entry");
}

StateSpace SimilarityTransform(const StateSpace& sys, const Eigen::MatrixXd& T) {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(T);
  return StateSpace(lu.solve(sys.A * T), lu.solve(sys.B), sys.C * T, sys.D, sys.Ts);
}

}  // namespace hinfdob::lft
