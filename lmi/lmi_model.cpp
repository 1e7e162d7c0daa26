#include "lmi/lmi_model.h"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace hinfdob::lmi {

namespace {
using Eigen::MatrixXd;

void SameSize(const Expr& a, const Expr& b, const char* op) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    std::ostringstream os;
    os << "Expr " << op << ": sizes " << a.rows() << "x" << a.cols() << " and " << b.rows() << "x" << b.cols();
    throw std::invalid_argument(os.str());
  }
}

MatrixXd VariableValue(const Variable& v, const Eigen::VectorXd& x) {
  MatrixXd m(v.rows, v.cols);
  if (v.symmetric) {
    for (int p = 0; p < v.rows; ++p)
      for (int q = p; q < v.rows; ++q) m(p, q) = m(q, p) = x[v.offset + SymIndex(v.rows, p, q)];
  } else {
    for (int p = 0; p < v.rows; ++p)
      for (int q = 0; q < v.cols; ++q) m(p, q) = x[v.offset + p * v.cols + q];
  }
  return m;
}
}  // namespace

Expr::Expr(const MatrixXd& constant) : rows_(constant.rows()), cols_(constant.cols()), constant_(constant) {}

Expr::Expr(const Variable& v) : rows_(v.rows), cols_(v.cols), constant_(MatrixXd::Zero(v.rows, v.cols)) {
  if (v.rows == 1 && v.cols == 1)
    scalar_terms_.push_back({v, MatrixXd::Ones(1, 1), 0, 0});
  else
    terms_.push_back({v, MatrixXd::Identity(v.rows, v.rows), MatrixXd::Identity(v.cols, v.cols), false, 0, 0});
}

Expr Expr::Zero(int rows, int cols) { return Expr(MatrixXd::Zero(rows, cols)); }

Expr Expr::T() const {
  Expr e;
  e.rows_ = cols_;
  e.cols_ = rows_;
  e.constant_ = constant_.transpose();
  for (const auto& t : terms_)
    e.terms_.push_back({t.var, t.R.transpose(), t.L.transpose(), !t.transposed, t.col_offset, t.row_offset});
  for (const auto& s : scalar_terms_) e.scalar_terms_.push_back({s.var, s.M.transpose(), s.col_offset, s.row_offset});
  return e;
}

Expr Expr::operator-() const { return -1.0 * (*this); }

Expr operator+(const Expr& a, const Expr& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  SameSize(a, b, "+");
  Expr e = a;
  e.constant_ += b.constant_;
  e.terms_.insert(e.terms_.end(), b.terms_.begin(), b.terms_.end());
  e.scalar_terms_.insert(e.scalar_terms_.end(), b.scalar_terms_.begin(), b.scalar_terms_.end());
  return e;
}

Expr operator-(const Expr& a, const Expr& b) { return a + (-1.0) * b; }

Expr operator*(double s, const Expr& x) {
  Expr e = x;
  e.constant_ *= s;
  for (auto& t : e.terms_) t.L *= s;
  for (auto& t : e.scalar_terms_) t.M *= s;
  return e;
}

Expr operator*(const MatrixXd& M, const Expr& x) {
  if (M.cols() != x.rows()) {
    std::ostringstream os;
    os << "Expr product: " << M.rows() << "x" << M.cols() << " times " << x.rows() << "x" << x.cols();
    throw std::invalid_argument(os.str());
  }
  Expr e;
  e.rows_ = M.rows();
  e.cols_ = x.cols();
  e.constant_ = M * x.constant_;
  for (const auto& t : x.terms_)
    e.terms_.push_back({t.var, M.middleCols(t.row_offset, t.L.rows()) * t.L, t.R, t.transposed, 0, t.col_offset});
  for (const auto& s : x.scalar_terms_)
    e.scalar_terms_.push_back({s.var, M.middleCols(s.row_offset, s.M.rows()) * s.M, 0, s.col_offset});
  return e;
}

Expr operator*(const Expr& x, const MatrixXd& M) {
  if (x.cols() != M.rows()) {
    std::ostringstream os;
    os << "Expr product: " << x.rows() << "x" << x.cols() << " times " << M.rows() << "x" << M.cols();
    throw std::invalid_argument(os.str());
  }
  Expr e;
  e.rows_ = x.rows();
  e.cols_ = M.cols();
  e.constant_ = x.constant_ * M;
  for (const auto& t : x.terms_)
    e.terms_.push_back({t.var, t.L, t.R * M.middleRows(t.col_offset, t.R.cols()), t.transposed, t.row_offset, 0});
  for (const auto& s : x.scalar_terms_)
    e.scalar_terms_.push_back({s.var, s.M * M.middleRows(s.col_offset, s.M.cols()), s.row_offset, 0});
  return e;
}

Expr operator*(const Variable& v, const MatrixXd& M) {
  if (v.rows != 1 || v.cols != 1) throw std::invalid_argument("Variable * matrix: the variable must be 1x1");
  Expr e(MatrixXd::Zero(M.rows(), M.cols()));
  e.scalar_terms_.push_back({v, M, 0, 0});
  return e;
}

MatrixXd Expr::Evaluate(const Eigen::VectorXd& x) const {
  MatrixXd m = constant_;
  for (const auto& t : terms_) {
    const MatrixXd V = VariableValue(t.var, x);
    m.block(t.row_offset, t.col_offset, t.L.rows(), t.R.cols()) +=
        t.L * (t.transposed ? MatrixXd(V.transpose()) : V) * t.R;
  }
  for (const auto& s : scalar_terms_)
    m.block(s.row_offset, s.col_offset, s.M.rows(), s.M.cols()) += x[s.var.offset] * s.M;
  return m;
}

Expr Block(const std::vector<std::vector<Expr>>& blocks) {
  const size_t nr = blocks.size();
  if (nr == 0) return Expr();
  const size_t nc = blocks[0].size();
  std::vector<int> h(nr, -1), w(nc, -1);
  for (size_t i = 0; i < nr; ++i) {
    if (blocks[i].size() != nc) throw std::invalid_argument("Block: rows of different lengths");
    for (size_t j = 0; j < nc; ++j) {
      const Expr& b = blocks[i][j];
      if (b.empty()) continue;
      if (h[i] >= 0 && h[i] != b.rows()) throw std::invalid_argument("Block: inconsistent heights in block row " + std::to_string(i));
      if (w[j] >= 0 && w[j] != b.cols()) throw std::invalid_argument("Block: inconsistent widths in block column " + std::to_string(j));
      h[i] = b.rows();
      w[j] = b.cols();
    }
  }
  for (size_t i = 0; i < nr; ++i)
    if (h[i] < 0) throw std::invalid_argument("Block: block row " + std::to_string(i) + " has no sized entry");
  for (size_t j = 0; j < nc; ++j)
    if (w[j] < 0) throw std::invalid_argument("Block: block column " + std::to_string(j) + " has no sized entry");
  Expr e;
  for (int v : h) e.rows_ += v;
  for (int v : w) e.cols_ += v;
  e.constant_ = MatrixXd::Zero(e.rows_, e.cols_);
  int r0 = 0;
  for (size_t i = 0; i < nr; ++i) {
    int c0 = 0;
    for (size_t j = 0; j < nc; ++j) {
      const Expr& b = blocks[i][j];
      if (!b.empty()) {
        e.constant_.block(r0, c0, h[i], w[j]) = b.constant_;
        for (auto t : b.terms_) {
          t.row_offset += r0;
          t.col_offset += c0;
          e.terms_.push_back(std::move(t));
        }
        for (auto s : b.scalar_terms_) {
          s.row_offset += r0;
          s.col_offset += c0;
          e.scalar_terms_.push_back(std::move(s));
        }
      }
      c0 += w[j];
    }
    r0 += h[i];
  }
  return e;
}

Expr SymBlock(const std::vector<std::vector<Expr>>& upper) {
  std::vector<std::vector<Expr>> full = upper;
  for (size_t i = 0; i < full.size(); ++i)
    for (size_t j = 0; j < i && j < full[i].size(); ++j) {
      if (!full[i][j].empty()) throw std::invalid_argument("SymBlock: entries below the diagonal must be empty");
      if (!upper[j][i].empty()) full[i][j] = upper[j][i].T();
    }
  return Block(full);
}

Expr He(const Expr& e) { return e + e.T(); }

Expr Trace(const Expr& e) {
  if (e.rows() != e.cols()) throw std::invalid_argument("Trace: expression is not square");
  Expr t = Expr::Zero(1, 1);
  for (int i = 0; i < e.rows(); ++i) {
    const Eigen::MatrixXd ei = Eigen::MatrixXd::Identity(e.rows(), e.rows()).col(i);
    t = t + (ei.transpose() * e) * ei;
  }
  return t;
}

Variable LmiProblem::Add(int rows, int cols, bool sym, const std::string& name) {
  if (rows <= 0 || cols <= 0) throw std::invalid_argument("variable '" + name + "' must have positive size");
  Variable v;
  v.id = static_cast<int>(vars_.size());
  v.rows = rows;
  v.cols = cols;
  v.symmetric = sym;
  v.offset = num_scalars_;
  num_scalars_ += v.NumScalars();
  vars_.push_back(v);
  var_names_.push_back(name);
  return v;
}

Variable LmiProblem::Symmetric(int n, const std::string& name) { return Add(n, n, true, name); }
Variable LmiProblem::Full(int rows, int cols, const std::string& name) { return Add(rows, cols, false, name); }
Variable LmiProblem::Scalar(const std::string& name) { return Add(1, 1, true, name); }

int LmiProblem::AddLmi(const Expr& e, const std::string& name) {
  if (e.rows() != e.cols() || e.rows() == 0)
    throw std::invalid_argument("LMI '" + name + "' must be square and non-empty, got " + std::to_string(e.rows()) +
                                "x" + std::to_string(e.cols()));
  lmis_.push_back({e, name});
  return static_cast<int>(lmis_.size()) - 1;
}

void LmiProblem::Minimize(const Expr& objective) {
  if (objective.rows() != 1 || objective.cols() != 1) throw std::invalid_argument("objective must be 1x1");
  objective_ = objective;
}

namespace {

// One coefficient of one scalar in 16 bytes (a large LMI has ~1e5-1e6 of them):
// key = (var, i, j, lower) packed as var << 43 | i << 22 | j << 1 | lower, with
// i <= j after folding (lower: the entry came from below the diagonal).
struct Trip {
  std::uint64_t key;
  double v;
  int Var() const { return static_cast<int>(key >> 43); }
  std::uint64_t Position() const { return (key >> 1) & ((std::uint64_t{1} << 42) - 1); }  // (i, j)
  int I() const { return static_cast<int>((key >> 22) & kIndexMask); }
  int J() const { return static_cast<int>((key >> 1) & kIndexMask); }
  bool Lower() const { return key & 1; }
  static constexpr std::uint64_t kIndexMask = (std::uint64_t{1} << 21) - 1;
  static Trip Of(int var, int i, int j, double v) {
    const bool lower = i > j;
    if (lower) std::swap(i, j);
    return {static_cast<std::uint64_t>(var) << 43 | static_cast<std::uint64_t>(i) << 22 |
                static_cast<std::uint64_t>(j) << 1 | (lower ? 1u : 0u),
            v};
  }
};
/// The packing's limits: scalars and LMI rows below 2^21.
constexpr int kMaxPackedIndex = 1 << 21;

// How many triplets Expand appends for e (its storage is reserved once).
size_t ExpandedSize(const Expr& e) {
  auto nnz = [](const auto& v) { return static_cast<size_t>((v.array() != 0.0).count()); };
  size_t n = 0;
  for (const auto& t : e.terms()) {
    const Variable& v = t.var;
    std::vector<size_t> lc(t.L.cols()), rr(t.R.rows());
    for (Eigen::Index a = 0; a < t.L.cols(); ++a) lc[a] = nnz(t.L.col(a));
    for (Eigen::Index b = 0; b < t.R.rows(); ++b) rr[b] = nnz(t.R.row(b));
    if (v.symmetric) {
      for (int p = 0; p < v.rows; ++p)
        for (int q = p; q < v.rows; ++q) n += lc[p] * rr[q] + (p != q ? lc[q] * rr[p] : 0);
    } else {
      for (int p = 0; p < v.rows; ++p)
        for (int q = 0; q < v.cols; ++q) n += t.transposed ? lc[q] * rr[p] : lc[p] * rr[q];
    }
  }
  for (const auto& s : e.scalar_terms()) n += nnz(s.M);
  return n;
}

// Appends the coefficient matrices of every scalar of `e` (in its own
// coordinates) as triplets; the constant is returned separately.
void Expand(const Expr& e, std::vector<Trip>& out) {
  auto outer = [&](int k, const Eigen::Ref<const Eigen::VectorXd>& l, const Eigen::Ref<const Eigen::RowVectorXd>& r,
                   int ro, int co) {
    for (Eigen::Index a = 0; a < l.size(); ++a) {
      if (l[a] == 0.0) continue;
      for (Eigen::Index b = 0; b < r.size(); ++b)
        if (r[b] != 0.0) out.push_back(Trip::Of(k, ro + static_cast<int>(a), co + static_cast<int>(b), l[a] * r[b]));
    }
  };
  for (const auto& t : e.terms()) {
    const Variable& v = t.var;
    if (v.symmetric) {
      for (int p = 0; p < v.rows; ++p)
        for (int q = p; q < v.rows; ++q) {
          const int k = v.offset + SymIndex(v.rows, p, q);
          outer(k, t.L.col(p), t.R.row(q), t.row_offset, t.col_offset);
          if (p != q) outer(k, t.L.col(q), t.R.row(p), t.row_offset, t.col_offset);
        }
    } else {
      for (int p = 0; p < v.rows; ++p)
        for (int q = 0; q < v.cols; ++q) {
          const int k = v.offset + p * v.cols + q;
          if (t.transposed)
            outer(k, t.L.col(q), t.R.row(p), t.row_offset, t.col_offset);
          else
            outer(k, t.L.col(p), t.R.row(q), t.row_offset, t.col_offset);
        }
    }
  }
  for (const auto& s : e.scalar_terms())
    for (Eigen::Index a = 0; a < s.M.rows(); ++a)
      for (Eigen::Index b = 0; b < s.M.cols(); ++b)
        if (s.M(a, b) != 0.0)
          out.push_back(Trip::Of(s.var.offset, s.row_offset + static_cast<int>(a), s.col_offset + static_cast<int>(b),
                                 s.M(a, b)));
}

// The Kronecker structure of a dense LMI (see BlockStructure): every term as
// full-size (L, R), then terms of the same variable merged where they share L
// (R's add) and then where they share R (L's add). For the bounded-real LMIs
// this leaves ~3 terms per matrix variable, e.g. P [I A B 0] + [0 A' B' 0]' P + P
// in the second diagonal block.
BlockStructure Structure(const Expr& e) {
  const int N = e.rows();
  BlockStructure bs;
  auto same = [](const MatrixXd& a, const MatrixXd& b) {
    return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
  };
  std::vector<KronTerm> raw;
  for (const auto& t : e.terms()) {
    KronTerm k;
    k.offset = t.var.offset;
    k.rows = t.var.rows;
    k.cols = t.var.cols;
    k.symmetric = t.var.symmetric;
    k.transposed = t.transposed && !t.var.symmetric;
    k.L = MatrixXd::Zero(N, t.L.cols());
    k.L.middleRows(t.row_offset, t.L.rows()) = t.L;
    k.R = MatrixXd::Zero(t.R.rows(), N);
    k.R.middleCols(t.col_offset, t.R.cols()) = t.R;
    raw.push_back(std::move(k));
  }
  auto merge = [&](std::vector<KronTerm> in, bool by_left) {
    std::vector<KronTerm> out;
    for (auto& k : in) {
      auto it = std::find_if(out.begin(), out.end(), [&](const KronTerm& o) {
        return o.offset == k.offset && o.transposed == k.transposed && (by_left ? same(o.L, k.L) : same(o.R, k.R));
      });
      if (it == out.end())
        out.push_back(std::move(k));
      else if (by_left)
        it->R += k.R;
      else
        it->L += k.L;
    }
    return out;
  };
  bs.terms = merge(merge(std::move(raw), true), false);
  for (const auto& s : e.scalar_terms()) {
    auto it = std::find_if(bs.scalars.begin(), bs.scalars.end(), [&](const KronScalar& k) { return k.var == s.var.offset; });
    if (it == bs.scalars.end()) {
      bs.scalars.push_back({s.var.offset, MatrixXd::Zero(N, N)});
      it = bs.scalars.end() - 1;
    }
    it->M.block(s.row_offset, s.col_offset, s.M.rows(), s.M.cols()) += s.M;
  }
  return bs;
}

}  // namespace

SdpProblem LmiProblem::ToSdp() const {
  int rows = 0;
  for (const auto& l : lmis_) rows = std::max(rows, static_cast<int>(l.e.rows()));
  if (num_scalars_ >= kMaxPackedIndex || rows >= kMaxPackedIndex)
    throw std::length_error("LmiProblem::ToSdp: " + std::to_string(num_scalars_) + " scalars and LMIs of up to " +
                            std::to_string(rows) + " rows; the SDP form holds fewer than 2^21 of each");
  SdpProblem p;
  p.c = Eigen::VectorXd::Zero(num_scalars_);
  p.F.assign(num_scalars_ + 1, {});
  // Layout: dense blocks for the LMIs of size > 1 in order, then one diagonal block for the 1x1 ones.
  int nscalar_lmis = 0;
  for (const auto& l : lmis_)
    if (l.e.rows() == 1) ++nscalar_lmis;
  std::vector<int> dense_block(lmis_.size(), -1), diag_index(lmis_.size(), -1);
  for (size_t k = 0; k < lmis_.size(); ++k) {
    if (lmis_[k].e.rows() > 1) {
      dense_block[k] = static_cast<int>(p.block_sizes.size());
      p.block_sizes.push_back(lmis_[k].e.rows());
    }
  }
  const int diag_block = static_cast<int>(p.block_sizes.size());
  if (nscalar_lmis > 0) p.block_sizes.push_back(-nscalar_lmis);
  int next_diag = 0;
  for (size_t k = 0; k < lmis_.size(); ++k)
    if (lmis_[k].e.rows() == 1) diag_index[k] = next_diag++;

  p.structure.assign(p.block_sizes.size(), BlockStructure{});
  struct Acc {
    int var, i, j;
    double up = 0, lo = 0;
  };
  std::vector<Trip> trips, by_var;  // one LMI's at a time (the storage is reused)
  std::vector<Acc> acc;
  std::vector<int> count(num_scalars_ + 1, 0), touched;  // triplets per scalar; the scalars one LMI touches
  size_t most = 0;
  for (const auto& l : lmis_) most = std::max(most, ExpandedSize(l.e));
  trips.reserve(most);
  by_var.resize(most);
  for (size_t k = 0; k < lmis_.size(); ++k) {
    const Expr& e = lmis_[k].e;
    if (dense_block[k] >= 0) p.structure[dense_block[k]] = Structure(e);
    trips.clear();
    acc.clear();
    touched.clear();
    Expand(e, trips);
    const MatrixXd& C = e.constant();
    const double scale = std::max(1.0, C.cwiseAbs().maxCoeff());
    // Each (i, j) below the diagonal is folded onto (j, i) (Trip::Of), remembering
    // which side it came from; both sides must agree (symmetry check). The
    // triplets are grouped by scalar (a counting sort, in the order Expand made
    // them) and ordered by (i, j) within a scalar by a stable sort: every sum
    // below adds its terms in Expand's order.
    for (const auto& t : trips)
      if (count[t.Var()]++ == 0) touched.push_back(t.Var());
    std::sort(touched.begin(), touched.end());
    int start = 0;
    for (int v : touched) std::swap(start, count[v]), start += count[v];  // count[v]: where v's triplets start
    for (const auto& t : trips) by_var[count[t.Var()]++] = t;              // count[v]: where they end
    int begin = 0;
    for (int v : touched) {
      const int end = count[v];
      count[v] = 0;
      std::stable_sort(by_var.begin() + begin, by_var.begin() + end,
                       [](const Trip& a, const Trip& b) { return a.Position() < b.Position(); });
      for (int q = begin; q < end; ++q) {
        const Trip& t = by_var[q];
        if (acc.empty() || acc.back().i != t.I() || acc.back().j != t.J() || acc.back().var != v)
          acc.push_back({v, t.I(), t.J()});
        (t.Lower() ? acc.back().lo : acc.back().up) += t.v;
      }
      begin = end;
    }
    double maxcoef = 0.0;
    for (const auto& a : acc) maxcoef = std::max({maxcoef, std::abs(a.up), std::abs(a.lo)});
    for (const auto& a : acc) {
      double v = a.up;
      if (a.i != a.j) {
        if (std::abs(a.up - a.lo) > kSymmetryRelTol * std::max(1.0, maxcoef))
          throw std::logic_error("LMI '" + lmis_[k].name + "' is not symmetric in variable '" +
                                 var_names_[std::upper_bound(vars_.begin(), vars_.end(), a.var,
                                                             [](int x, const Variable& vv) { return x < vv.offset; }) -
                                            vars_.begin() - 1] +
                                 "'");
        v = 0.5 * (a.up + a.lo);
      }
      if (v == 0.0) continue;
      if (dense_block[k] >= 0)
        p.F[a.var + 1].push_back({dense_block[k], a.i, a.j, v});
      else
        p.F[a.var + 1].push_back({diag_block, diag_index[k], diag_index[k], v});
    }
    if ((C - C.transpose()).cwiseAbs().maxCoeff() > kSymmetryRelTol * scale)
      throw std::logic_error("LMI '" + lmis_[k].name + "' has a non-symmetric constant part");
    for (int i = 0; i < C.rows(); ++i)
      for (int j = i; j < C.cols(); ++j) {
        const double v = 0.5 * (C(i, j) + C(j, i));
        if (v == 0.0) continue;
        if (dense_block[k] >= 0)
          p.F[0].push_back({dense_block[k], i, j, -v});
        else
          p.F[0].push_back({diag_block, diag_index[k], diag_index[k], -v});
      }
  }
  if (!objective_.empty()) {
    std::vector<Trip> trips;
    Expand(objective_, trips);
    for (const auto& t : trips) p.c[t.Var()] += t.v;
  }
  p.Validate();
  return p;
}

MatrixXd LmiProblem::Value(const Variable& v, const Eigen::VectorXd& x) const { return VariableValue(v, x); }

void LmiProblem::SetValue(const Variable& v, const MatrixXd& value, Eigen::VectorXd* x) const {
  if (value.rows() != v.rows || value.cols() != v.cols)
    throw std::invalid_argument("LmiProblem::SetValue: value is " + std::to_string(value.rows()) + " x " +
                                std::to_string(value.cols()) + ", the variable " + std::to_string(v.rows) + " x " +
                                std::to_string(v.cols));
  if (x->size() != num_scalars_)
    throw std::invalid_argument("LmiProblem::SetValue: x has " + std::to_string(x->size()) + " entries, the problem " +
                                std::to_string(num_scalars_));
  if (v.symmetric) {
    for (int p = 0; p < v.rows; ++p)
      for (int q = p; q < v.rows; ++q) (*x)[v.offset + SymIndex(v.rows, p, q)] = 0.5 * (value(p, q) + value(q, p));
  } else {
    for (int p = 0; p < v.rows; ++p)
      for (int q = 0; q < v.cols; ++q) (*x)[v.offset + p * v.cols + q] = value(p, q);
  }
}

double LmiProblem::ObjectiveValue(const Eigen::VectorXd& x) const {
  return objective_.empty() ? 0.0 : objective_.Evaluate(x)(0, 0);
}

MatrixXd LmiProblem::Dual(int k, const SdpResult& r) const {
  int dense = 0, diag = 0;
  for (int j = 0; j < k; ++j) (lmis_[j].e.rows() > 1 ? dense : diag)++;
  if (lmis_[k].e.rows() > 1) return r.Z.at(dense);
  int nd = 0;
  for (const auto& l : lmis_)
    if (l.e.rows() > 1) ++nd;
  return r.Z.at(nd).block(diag, 0, 1, 1);
}

}  // namespace hinfdob::lmi
