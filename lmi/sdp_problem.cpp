#include "lmi/sdp_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace hinfdob::lmi {

int SdpProblem::TotalDim() const {
  long long n = 0;  // summed in 64 bits: a problem from a file may not fit an int
  for (int b = 0; b < num_blocks(); ++b) n += BlockDim(b);
  if (n > std::numeric_limits<int>::max())
    throw std::invalid_argument("SdpProblem: total block dimension " + std::to_string(n) + " does not fit an int");
  return static_cast<int>(n);
}

void SdpProblem::Validate() {
  if (F.size() != static_cast<size_t>(num_vars()) + 1) {
    std::ostringstream os;
    os << "SdpProblem: " << F.size() << " constraint matrices for " << num_vars() << " variables (need m + 1)";
    throw std::invalid_argument(os.str());
  }
  for (int b = 0; b < num_blocks(); ++b) {
    if (block_sizes[b] == 0) throw std::invalid_argument("SdpProblem: block of size 0");
    if (block_sizes[b] == std::numeric_limits<int>::min())
      throw std::invalid_argument("SdpProblem: block size out of range");
  }
  (void)TotalDim();
  for (size_t i = 0; i < F.size(); ++i) {
    auto& e = F[i];
    for (auto& t : e) {
      if (t.block < 0 || t.block >= num_blocks())
        throw std::invalid_argument("SdpProblem: F_" + std::to_string(i) + " entry in block " +
                                    std::to_string(t.block + 1) + " of " + std::to_string(num_blocks()));
      if (t.row > t.col) std::swap(t.row, t.col);
      const int n = BlockDim(t.block);
      if (t.row < 0 || t.col >= n)
        throw std::invalid_argument("SdpProblem: F_" + std::to_string(i) + " entry (" + std::to_string(t.row + 1) +
                                    "," + std::to_string(t.col + 1) + ") outside block " +
                                    std::to_string(t.block + 1) + " of size " + std::to_string(n));
      if (IsDiagonal(t.block) && t.row != t.col)
        throw std::invalid_argument("SdpProblem: F_" + std::to_string(i) + " off-diagonal entry in diagonal block " +
                                    std::to_string(t.block + 1));
      if (!std::isfinite(t.value)) throw std::invalid_argument("SdpProblem: non-finite entry in F_" + std::to_string(i));
    }
    const auto before = [](const SdpEntry& a, const SdpEntry& b) {
      return std::tie(a.block, a.row, a.col) < std::tie(b.block, b.row, b.col);
    };
    // In order, each position once and no zero (as LmiProblem::ToSdp makes
    // them): nothing to sort or merge.
    bool canonical = true;
    for (size_t k = 0; k < e.size() && canonical; ++k)
      canonical = e[k].value != 0.0 && (k == 0 || before(e[k - 1], e[k]));
    if (canonical) continue;
    std::sort(e.begin(), e.end(), before);
    std::vector<SdpEntry> merged;
    for (const auto& t : e) {
      if (!merged.empty() && merged.back().block == t.block && merged.back().row == t.row &&
          merged.back().col == t.col)
        merged.back().value += t.value;
      else
        merged.push_back(t);
    }
    merged.erase(std::remove_if(merged.begin(), merged.end(), [](const SdpEntry& t) { return t.value == 0.0; }),
                 merged.end());
    e.swap(merged);
  }
  for (int i = 0; i < num_vars(); ++i)
    if (!std::isfinite(c[i])) throw std::invalid_argument("SdpProblem: non-finite c_" + std::to_string(i + 1));
}

namespace {
BlockMatrix Zeros(const SdpProblem& p) {
  BlockMatrix m(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b)
    m[b] = p.IsDiagonal(b) ? Eigen::MatrixXd::Zero(p.BlockDim(b), 1)
                           : Eigen::MatrixXd::Zero(p.BlockDim(b), p.BlockDim(b));
  return m;
}

void AddScaled(const SdpProblem& p, BlockMatrix& m, int i, double s) {
  for (const auto& t : p.F[i]) {
    if (p.IsDiagonal(t.block)) {
      m[t.block](t.row, 0) += s * t.value;
    } else {
      m[t.block](t.row, t.col) += s * t.value;
      if (t.row != t.col) m[t.block](t.col, t.row) += s * t.value;
    }
  }
}
}  // namespace

BlockMatrix EvaluateSlack(const SdpProblem& p, const Eigen::VectorXd& x) {
  BlockMatrix m = Zeros(p);
  AddScaled(p, m, 0, -1.0);
  for (int i = 0; i < p.num_vars(); ++i)
    if (x[i] != 0.0) AddScaled(p, m, i + 1, x[i]);
  return m;
}

double InnerWithF(const SdpProblem& p, int i, const BlockMatrix& Y) {
  double s = 0.0;
  for (const auto& t : p.F[i]) {
    if (p.IsDiagonal(t.block))
      s += t.value * Y[t.block](t.row, 0);
    else
      s += (t.row == t.col ? 1.0 : 2.0) * t.value * Y[t.block](t.row, t.col);
  }
  return s;
}

BlockMatrix LinearPart(const SdpProblem& p, const Eigen::VectorXd& v) {
  BlockMatrix out(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b)
    out[b] = p.IsDiagonal(b) ? Eigen::MatrixXd::Zero(p.BlockDim(b), 1) : Eigen::MatrixXd::Zero(p.BlockDim(b), p.BlockDim(b));
  for (int i = 0; i < p.num_vars(); ++i) {
    if (v[i] == 0.0) continue;
    for (const auto& t : p.F[i + 1]) {
      if (p.IsDiagonal(t.block)) {
        out[t.block](t.row, 0) += v[i] * t.value;
      } else {
        out[t.block](t.row, t.col) += v[i] * t.value;
        if (t.row != t.col) out[t.block](t.col, t.row) += v[i] * t.value;
      }
    }
  }
  return out;
}

Eigen::VectorXd ApplyAdjoint(const SdpProblem& p, const BlockMatrix& Y) {
  Eigen::VectorXd r(p.num_vars());
  for (int i = 0; i < p.num_vars(); ++i) r[i] = InnerWithF(p, i + 1, Y);
  return r;
}

double MinEigenvalue(const SdpProblem& p, const BlockMatrix& Y) {
  double lo = std::numeric_limits<double>::infinity();
  for (int b = 0; b < p.num_blocks(); ++b) {
    if (p.IsDiagonal(b)) {
      lo = std::min(lo, Y[b].minCoeff());
    } else {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Y[b], Eigen::EigenvaluesOnly);
      // Not converged (or not finite): no eigenvalue is known, so none is trusted to be >= 0.
      if (es.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
      lo = std::min(lo, es.eigenvalues()(0));
    }
  }
  return lo;
}

double Inner(const SdpProblem& p, const BlockMatrix& A, const BlockMatrix& B) {
  double s = 0.0;
  for (int b = 0; b < p.num_blocks(); ++b) s += A[b].cwiseProduct(B[b]).sum();
  return s;
}

std::vector<bool> CompleteStructure(const SdpProblem& p) {
  std::vector<bool> complete(p.num_blocks(), false);
  if (static_cast<int>(p.structure.size()) != p.num_blocks()) return complete;
  for (int b = 0; b < p.num_blocks(); ++b) {
    const BlockStructure& bs = p.structure[b];
    if (bs.empty() || p.IsDiagonal(b)) continue;
    std::vector<bool> covered(p.num_vars(), false);
    for (const auto& t : bs.terms)
      for (int k = 0; k < t.NumScalars(); ++k) covered[t.offset + k] = true;
    for (const auto& s : bs.scalars) covered[s.var] = true;
    bool ok = true;
    for (int i = 1; ok && i <= p.num_vars(); ++i)
      for (const auto& e : p.F[i])
        if (e.block == b && !covered[i - 1]) ok = false;
    complete[b] = ok;
  }
  return complete;
}

std::vector<int> KronEntryMap(const KronTerm& t) {
  const int er = static_cast<int>(t.L.cols()), ec = static_cast<int>(t.R.rows());
  std::vector<int> map(static_cast<size_t>(er) * ec);
  for (int a = 0; a < er; ++a)
    for (int c = 0; c < ec; ++c) {
      int r = t.transposed ? c : a, q = t.transposed ? a : c;
      int k;
      if (t.symmetric) {
        if (r > q) std::swap(r, q);
        k = SymIndex(t.rows, r, q);
      } else {
        k = r * t.cols + q;
      }
      map[static_cast<size_t>(a) * ec + c] = k;
    }
  return map;
}

double MaxAbsF0(const SdpProblem& p) {
  double m = 0.0;
  for (const auto& t : p.F[0]) m = std::max(m, std::abs(t.value));
  return m;
}

std::vector<double> DimacsErrors(const SdpProblem& p, const Eigen::VectorXd& x, const BlockMatrix& X,
                                 const BlockMatrix& Y) {
  const double cinf = p.c.size() ? p.c.cwiseAbs().maxCoeff() : 0.0;
  const double f0max = MaxAbsF0(p);
  const double cx = p.c.dot(x), fy = InnerWithF(p, 0, Y);
  std::vector<double> e(6);
  e[0] = (ApplyAdjoint(p, Y) - p.c).norm() / (1.0 + cinf);
  e[1] = std::max(0.0, -MinEigenvalue(p, Y)) / (1.0 + cinf);
  const BlockMatrix Xr = EvaluateSlack(p, x);
  double r2 = 0.0;
  for (int b = 0; b < p.num_blocks(); ++b) r2 += (X[b] - Xr[b]).squaredNorm();
  e[2] = std::sqrt(r2) / (1.0 + f0max);
  e[3] = std::max(0.0, -MinEigenvalue(p, X)) / (1.0 + f0max);
  e[4] = (cx - fy) / (1.0 + std::abs(cx) + std::abs(fy));
  e[5] = Inner(p, X, Y) / (1.0 + std::abs(cx) + std::abs(fy));
  return e;
}

}  // namespace hinfdob::lmi
