#include "lft/pid.h"

#include <cmath>

namespace hinfdob::lft {

double Pid::FilterPole(double ts) const {
  constexpr double kPi = 3.14159265358979323846;
  return derivative_filter_hz > 0.0 ? std::exp(-2.0 * kPi * derivative_filter_hz * ts) : 0.0;
}

StateSpace PidToSs(const Pid& pid, double ts) {
  const double a = pid.FilterPole(ts);
  const int n = (pid.ki != 0.0 ? 1 : 0) + (pid.kd != 0.0 ? 1 : 0);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B(n, 1), C(1, n), D(1, 1);
  D(0, 0) = pid.kp;
  int i = 0;
  if (pid.ki != 0.0) {  // ki Ts / (z - 1)
    A(i, i) = 1.0;
    B(i, 0) = 1.0;
    C(0, i) = pid.ki * ts;
    ++i;
  }
  if (pid.kd != 0.0) {  // g (z - 1)/(z - a) = g + g (a - 1)/(z - a),  g = kd (1 - a)/Ts
    const double g = pid.kd * (1.0 - a) / ts;
    A(i, i) = a;
    B(i, 0) = 1.0;
    C(0, i) = g * (a - 1.0);
    D(0, 0) += g;
  }
  return StateSpace(A, B, C, D, ts);
}

}  // namespace hinfdob::lft
