#include "lft/polynomial.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hinfdob::lft {

namespace {
// Roots whose imaginary part is below this (relative to max(1,|r|)) after the
// companion eigen-solve are rounding noise of a real root: the QR algorithm
// returns real roots of real matrices with |Im| ~ eps * ||companion||, and
// multiple roots split by ~ eps^(1/k); 1e-9 keeps double roots (split ~1e-8)
// as a close pair but still rounds exact real roots.
constexpr double kRealRootTol = 1e-9;
}  // namespace

Complex PolyEval(const Eigen::VectorXd& p, Complex z) {
  Complex acc = 0.0;
  for (Eigen::Index i = 0; i < p.size(); ++i) acc = acc * z + p[i];
  return acc;
}

Eigen::VectorXd PolyMul(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() == 0 || b.size() == 0) return Eigen::VectorXd();
  Eigen::VectorXd c = Eigen::VectorXd::Zero(a.size() + b.size() - 1);
  for (Eigen::Index i = 0; i < a.size(); ++i)
    for (Eigen::Index j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

Roots PolyRoots(const Eigen::VectorXd& p) {
  if (p.size() == 0) throw std::invalid_argument("PolyRoots: empty polynomial");
  if (p[0] == 0.0) throw std::invalid_argument("PolyRoots: leading coefficient is zero");
  const Eigen::Index n = p.size() - 1;
  Roots r;
  if (n == 0) return r;
  // Companion matrix, then a diagonal similarity (Osborne balancing by powers of 2)
  // so the eigenvalue problem is as well conditioned as the polynomial allows.
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) c(0, j) = -p[j + 1] / p[0];
  for (Eigen::Index i = 1; i < n; ++i) c(i, i - 1) = 1.0;
  for (int sweep = 0; sweep < 30; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      double row = c.row(i).cwiseAbs().sum() - std::abs(c(i, i));
      double col = c.col(i).cwiseAbs().sum() - std::abs(c(i, i));
      if (row == 0.0 || col == 0.0) continue;
      int e = 0;
      std::frexp(std::sqrt(row / col), &e);
      if (e != 0 && std::abs(e) > 0) {
        double f = std::ldexp(1.0, e);
        if ((col * f + row / f) < 0.95 * (col + row)) {
          c.col(i) *= f;
          c.row(i) /= f;
          changed = true;
        }
      }
    }
    if (!changed) break;
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(c, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("PolyRoots: eigenvalue solver failed");
  for (Eigen::Index i = 0; i < n; ++i) r.push_back(es.eigenvalues()[i]);
  NormalizeConjugates(r, kRealRootTol);
  SortRoots(r);
  return r;
}

Eigen::VectorXd PolyFromRoots(const Roots& roots) {
  std::vector<Complex> c{1.0};
  for (const Complex& r : roots) {
    std::vector<Complex> next(c.size() + 1, 0.0);
    for (size_t i = 0; i < c.size(); ++i) {
      next[i] += c[i];
      next[i + 1] -= c[i] * r;
    }
    c.swap(next);
  }
  Eigen::VectorXd p(c.size());
  for (size_t i = 0; i < c.size(); ++i) p[static_cast<Eigen::Index>(i)] = c[i].real();
  return p;
}

bool NormalizeConjugates(Roots& roots, double rel_tol) {
  const size_t n = roots.size();
  std::vector<bool> done(n, false);
  for (size_t i = 0; i < n; ++i) {
    if (done[i]) continue;
    const double scale = std::max(1.0, std::abs(roots[i]));
    if (std::abs(roots[i].imag()) <= rel_tol * scale) {
      roots[i] = Complex(roots[i].real(), 0.0);
      done[i] = true;
      continue;
    }
    // Closest unmatched candidate for the conjugate.
    size_t best = n;
    double best_d = 0.0;
    for (size_t j = i + 1; j < n; ++j) {
      if (done[j]) continue;
      double d = std::abs(roots[j] - std::conj(roots[i]));
      if (best == n || d < best_d) {
        best = j;
        best_d = d;
      }
    }
    if (best == n || best_d > rel_tol * scale) return false;
    Complex avg = 0.5 * (roots[i] + std::conj(roots[best]));
    roots[i] = avg;
    roots[best] = std::conj(avg);
    done[i] = done[best] = true;
  }
  return true;
}

void SortRoots(Roots& roots) {
  std::sort(roots.begin(), roots.end(), [](const Complex& a, const Complex& b) {
    if (a.real() != b.real()) return a.real() < b.real();
    if (std::abs(a.imag()) != std::abs(b.imag())) return std::abs(a.imag()) < std::abs(b.imag());
    // positive imaginary part first, so pairs read (re+im, re-im)
    return a.imag() > b.imag();
  });
}

}  // namespace hinfdob::lft
