#include "lft/interconnect.h"

#include <sstream>
#include <stdexcept>

namespace hinfdob::lft {

namespace {
using Eigen::MatrixXd;

void SameTs(const StateSpace& a, const StateSpace& b, const char* what) {
  if (a.Ts != b.Ts) {
    std::ostringstream os;
    os << what << ": sample times differ (" << a.Ts << " vs " << b.Ts << ")";
    throw std::invalid_argument(os.str());
  }
}

void Shape(bool ok, const char* what, Eigen::Index a, Eigen::Index b) {
  if (!ok) {
    std::ostringstream os;
    os << what << ": dimension mismatch (" << a << " vs " << b << ")";
    throw std::invalid_argument(os.str());
  }
}
}  // namespace

StateSpace Append(const StateSpace& a, const StateSpace& b) {
  SameTs(a, b, "Append");
  const auto na = a.order(), nb = b.order();
  MatrixXd A = MatrixXd::Zero(na + nb, na + nb);
  MatrixXd B = MatrixXd::Zero(na + nb, a.inputs() + b.inputs());
  MatrixXd C = MatrixXd::Zero(a.outputs() + b.outputs(), na + nb);
  MatrixXd D = MatrixXd::Zero(a.outputs() + b.outputs(), a.inputs() + b.inputs());
  // Empty blocks are skipped: a block of a matrix with no storage would offset
  // its null data pointer (undefined behaviour, flagged by UBSan).
  auto put = [](MatrixXd& m, Eigen::Index r, Eigen::Index c, const MatrixXd& x) {
    if (x.size() > 0) m.block(r, c, x.rows(), x.cols()) = x;
  };
  put(A, 0, 0, a.A);
  put(A, na, na, b.A);
  put(B, 0, 0, a.B);
  put(B, na, a.inputs(), b.B);
  put(C, 0, 0, a.C);
  put(C, a.outputs(), na, b.C);
  put(D, 0, 0, a.D);
  put(D, a.outputs(), a.inputs(), b.D);
  return StateSpace(A, B, C, D, a.Ts);
}

StateSpace Connect(const StateSpace& s, const MatrixXd& Hy, const MatrixXd& Hw, const MatrixXd& Ky,
                   const MatrixXd& Kw) {
  const auto nv = s.inputs(), ny = s.outputs();
  Shape(Hy.rows() == nv && Hy.cols() == ny, "Connect(Hy)", Hy.rows(), nv);
  Shape(Hw.rows() == nv, "Connect(Hw)", Hw.rows(), nv);
  Shape(Ky.cols() == ny, "Connect(Ky)", Ky.cols(), ny);
  Shape(Kw.rows() == Ky.rows() && Kw.cols() == Hw.cols(), "Connect(Kw)", Kw.rows(), Ky.rows());
  MatrixXd M = MatrixXd::Identity(nv, nv) - Hy * s.D;
  MatrixXd L;
  if (nv > 0) {
    // M equilibrated by rows, then columns (E = R M C): a diagonal scaling keeps
    // a singular M singular, while one large feedthrough (a weight's D of 1e8)
    // would otherwise make a well-posed loop look singular to the LU's pivot
    // threshold. rcond from the 1-norms of E and of its inverse (exact for
    // these small loops); M^-1 = C E^-1 R.
    Eigen::VectorXd r = M.cwiseAbs().rowwise().maxCoeff();
    for (Eigen::Index i = 0; i < r.size(); ++i) r(i) = r(i) > 0 ? 1.0 / r(i) : 1.0;
    MatrixXd E = r.asDiagonal() * M;
    Eigen::VectorXd c = E.cwiseAbs().colwise().maxCoeff().transpose();
    for (Eigen::Index i = 0; i < c.size(); ++i) c(i) = c(i) > 0 ? 1.0 / c(i) : 1.0;
    E = E * c.asDiagonal();
    Eigen::FullPivLU<MatrixXd> lu(E);
    const MatrixXd Einv = lu.inverse();
    const double rcond = lu.isInvertible() ? 1.0 / (E.cwiseAbs().colwise().sum().maxCoeff() *
                                                   Einv.cwiseAbs().colwise().sum().maxCoeff())
                                           : 0.0;
    const MatrixXd Minv = c.asDiagonal() * Einv * r.asDiagonal();
    if (!(rcond >= kWellPosedRcond)) {
      std::ostringstream os;
      os << "ill-posed interconnection: I - Hy*D is singular (rcond " << rcond << ")";
      throw std::domain_error(os.str());
    }
    L = Minv;
  } else {
    L = MatrixXd(0, 0);
  }
  const MatrixXd LHyC = L * Hy * s.C;  // v = LHyC x + LHw w
  const MatrixXd LHw = L * Hw;
  MatrixXd A = s.A + s.B * LHyC;
  MatrixXd B = s.B * LHw;
  MatrixXd Cy = s.C + s.D * LHyC;
  MatrixXd Dy = s.D * LHw;
  return StateSpace(A, B, Ky * Cy, Ky * Dy + Kw, s.Ts);
}

StateSpace Series(const StateSpace& a, const StateSpace& b) {
  SameTs(a, b, "Series");
  Shape(a.outputs() == b.inputs(), "Series", a.outputs(), b.inputs());
  const auto na = a.order(), nb = b.order();
  MatrixXd A = MatrixXd::Zero(na + nb, na + nb);
  A.topLeftCorner(na, na) = a.A;
  A.bottomLeftCorner(nb, na) = b.B * a.C;
  A.bottomRightCorner(nb, nb) = b.A;
  MatrixXd B(na + nb, a.inputs());
  B << a.B, b.B * a.D;
  MatrixXd C(b.outputs(), na + nb);
  C << b.D * a.C, b.C;
  return StateSpace(A, B, C, b.D * a.D, a.Ts);
}

StateSpace Parallel(const StateSpace& a, const StateSpace& b) {
  SameTs(a, b, "Parallel");
  Shape(a.inputs() == b.inputs(), "Parallel(inputs)", a.inputs(), b.inputs());
  Shape(a.outputs() == b.outputs(), "Parallel(outputs)", a.outputs(), b.outputs());
  const auto na = a.order(), nb = b.order();
  MatrixXd A = MatrixXd::Zero(na + nb, na + nb);
  A.topLeftCorner(na, na) = a.A;
  A.bottomRightCorner(nb, nb) = b.A;
  MatrixXd B(na + nb, a.inputs());
  B << a.B, b.B;
  MatrixXd C(a.outputs(), na + nb);
  C << a.C, b.C;
  return StateSpace(A, B, C, a.D + b.D, a.Ts);
}

StateSpace Feedback(const StateSpace& g, const StateSpace& k, int sign) {
  Shape(k.inputs() == g.outputs() && k.outputs() == g.inputs(), "Feedback", k.inputs(), g.outputs());
  // v = [u_g; u_k] = [r + sign*y_k; y_g]; outputs y_g.
  const StateSpace s = Append(g, k);
  const auto m = g.inputs(), p = g.outputs();
  MatrixXd Hy = MatrixXd::Zero(m + p, p + m);
  Hy.topRightCorner(m, m) = static_cast<double>(sign) * MatrixXd::Identity(m, m);
  Hy.bottomLeftCorner(p, p) = MatrixXd::Identity(p, p);
  MatrixXd Hw = MatrixXd::Zero(m + p, m);
  Hw.topRows(m) = MatrixXd::Identity(m, m);
  MatrixXd Ky = MatrixXd::Zero(p, p + m);
  Ky.leftCols(p) = MatrixXd::Identity(p, p);
  return Connect(s, Hy, Hw, Ky, MatrixXd::Zero(p, m));
}

StateSpace Select(const StateSpace& sys, const std::vector<int>& out, const std::vector<int>& in) {
  MatrixXd B(sys.order(), in.size()), C(out.size(), sys.order()), D(out.size(), in.size());
  for (size_t j = 0; j < in.size(); ++j) {
    Shape(in[j] >= 0 && in[j] < sys.inputs(), "Select(input index)", in[j], sys.inputs());
    B.col(j) = sys.B.col(in[j]);
  }
  for (size_t i = 0; i < out.size(); ++i) {
    Shape(out[i] >= 0 && out[i] < sys.outputs(), "Select(output index)", out[i], sys.outputs());
    C.row(i) = sys.C.row(out[i]);
    for (size_t j = 0; j < in.size(); ++j) D(i, j) = sys.D(out[i], in[j]);
  }
  return StateSpace(sys.A, B, C, D, sys.Ts);
}

namespace {
std::vector<int> Range(Eigen::Index n) {
  std::vector<int> r(n);
  for (Eigen::Index i = 0; i < n; ++i) r[i] = static_cast<int>(i);
  return r;
}
}  // namespace

StateSpace SelectInputs(const StateSpace& sys, const std::vector<int>& in) {
  return Select(sys, Range(sys.outputs()), in);
}
StateSpace SelectOutputs(const StateSpace& sys, const std::vector<int>& out) {
  return Select(sys, out, Range(sys.inputs()));
}

StateSpace StarProduct(const StateSpace& p, const StateSpace& q, int nu, int ny) {
  SameTs(p, q, "StarProduct");
  const int pin = static_cast<int>(p.inputs()), pout = static_cast<int>(p.outputs());
  const int qin = static_cast<int>(q.inputs()), qout = static_cast<int>(q.outputs());
  Shape(nu <= pin && ny <= pout && ny <= qin && nu <= qout, "StarProduct", nu, ny);
  const int nwp = pin - nu, nzp = pout - ny, nwq = qin - ny, nzq = qout - nu;
  const StateSpace s = Append(p, q);
  // v = [w_P; u; y_in_Q; w_Q], y = [z_P; y; u_out_Q; z_Q]
  MatrixXd Hy = MatrixXd::Zero(pin + qin, pout + qout);
  Hy.block(nwp, pout, nu, nu) = MatrixXd::Identity(nu, nu);      // u <- Q's first nu outputs
  Hy.block(pin, nzp, ny, ny) = MatrixXd::Identity(ny, ny);       // Q's first ny inputs <- P's y
  MatrixXd Hw = MatrixXd::Zero(pin + qin, nwp + nwq);
  Hw.topLeftCorner(nwp, nwp) = MatrixXd::Identity(nwp, nwp);
  Hw.block(pin + ny, nwp, nwq, nwq) = MatrixXd::Identity(nwq, nwq);
  MatrixXd Ky = MatrixXd::Zero(nzp + nzq, pout + qout);
  Ky.topLeftCorner(nzp, nzp) = MatrixXd::Identity(nzp, nzp);
  Ky.block(nzp, pout + nu, nzq, nzq) = MatrixXd::Identity(nzq, nzq);
  return Connect(s, Hy, Hw, Ky, MatrixXd::Zero(nzp + nzq, nwp + nwq));
}

StateSpace LftLower(const StateSpace& p, const StateSpace& k) {
  return StarProduct(p, k, static_cast<int>(k.outputs()), static_cast<int>(k.inputs()));
}

StateSpace LftUpper(const StateSpace& p, const StateSpace& delta) {
  // F_u(P, Delta) = star(Delta, P) with Delta on top: Delta's outputs feed P's first inputs.
  return StarProduct(delta, p, static_cast<int>(delta.inputs()), static_cast<int>(delta.outputs()));
}

}  // namespace hinfdob::lft
