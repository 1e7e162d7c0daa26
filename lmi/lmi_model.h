// An LMI modeling layer: matrix decision variables, affine matrix expressions in
// matrix notation, LMI constraints and a linear objective, compiled to an
// SdpProblem in SDPA's convention. No hand-indexed F_i in client code.
//
//   LmiProblem lmi;
//   auto P = lmi.Symmetric(n, "P");
//   auto g = lmi.Scalar("gamma");
//   lmi.AddLmi(Block({{A.transpose() * P * A - P, ...}, ...}), "brl");   // >= 0
//   lmi.Minimize(g);
//   SdpResult r = IpoptSdpSolver().Solve(lmi.ToSdp());
//   Eigen::MatrixXd Pv = lmi.Value(P, r.x);
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "lmi/sdp_problem.h"
#include "lmi/sdp_solver.h"

namespace hinfdob::lmi {

/// A matrix decision variable (a handle; the problem owns the scalars).
struct Variable {
  int id = -1;
  int rows = 0, cols = 0;
  bool symmetric = false;
  int offset = 0;  ///< index of its first scalar in the SDP's x
  int NumScalars() const { return symmetric ? rows * (rows + 1) / 2 : rows * cols; }
};

/// An affine matrix expression  C + sum_t L_t V_t R_t (or L_t V_t^T R_t) + sum_s v_s M_s,
/// where v_s are 1x1 variables. Closed under +, -, scalar and constant-matrix
/// products, transposition and block assembly.
class Expr {
 public:
  Expr() = default;
  explicit Expr(const Eigen::MatrixXd& constant);  ///< a constant (explicit: keeps Eigen products unambiguous)
  Expr(const Variable& v);                // NOLINT: variables convert implicitly
  static Expr Zero(int rows, int cols);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  bool empty() const { return rows_ == 0 && cols_ == 0; }

  Expr T() const;  ///< transpose
  Expr operator-() const;
  friend Expr operator+(const Expr& a, const Expr& b);
  friend Expr operator-(const Expr& a, const Expr& b);
  friend Expr operator*(double s, const Expr& e);
  friend Expr operator*(const Eigen::MatrixXd& M, const Expr& e);
  friend Expr operator*(const Expr& e, const Eigen::MatrixXd& M);
  /// v * M for a 1x1 variable v (e.g. gamma * I).
  friend Expr operator*(const Variable& v, const Eigen::MatrixXd& M);

  /// Value at x (the SDP variable vector).
  Eigen::MatrixXd Evaluate(const Eigen::VectorXd& x) const;

  struct Term {
    Variable var;
    Eigen::MatrixXd L, R;  // rows x var.rows (or var.cols if transposed), ...
    bool transposed = false;
    int row_offset = 0, col_offset = 0;  // placement inside the expression
  };
  struct ScalarTerm {
    Variable var;  // 1 x 1
    Eigen::MatrixXd M;
    int row_offset = 0, col_offset = 0;
  };
  const Eigen::MatrixXd& constant() const { return constant_; }
  const std::vector<Term>& terms() const { return terms_; }
  const std::vector<ScalarTerm>& scalar_terms() const { return scalar_terms_; }

 private:
  friend Expr Block(const std::vector<std::vector<Expr>>& blocks);
  int rows_ = 0, cols_ = 0;
  Eigen::MatrixXd constant_;
  std::vector<Term> terms_;
  std::vector<ScalarTerm> scalar_terms_;
};

Expr operator+(const Expr& a, const Expr& b);
Expr operator-(const Expr& a, const Expr& b);
Expr operator*(double s, const Expr& e);
Expr operator*(const Eigen::MatrixXd& M, const Expr& e);
Expr operator*(const Expr& e, const Eigen::MatrixXd& M);
Expr operator*(const Variable& v, const Eigen::MatrixXd& M);

/// A block matrix; an empty Expr() stands for a zero block (its size taken from
/// its row and column). Throws std::invalid_argument on inconsistent sizes.
Expr Block(const std::vector<std::vector<Expr>>& blocks);
/// A symmetric block matrix from its upper triangle: entries below the diagonal
/// must be empty and are filled with the transposes of their mirror images.
Expr SymBlock(const std::vector<std::vector<Expr>>& upper);
/// e + e^T ("He" in the LMI literature).
Expr He(const Expr& e);
/// The trace of a square expression, as a 1x1 expression.
Expr Trace(const Expr& e);

class LmiProblem {
 public:
  Variable Symmetric(int n, const std::string& name);
  Variable Full(int rows, int cols, const std::string& name);
  Variable Scalar(const std::string& name);

  /// e >= 0 (positive semidefinite); e must be square and symmetric in every
  /// variable (checked when compiling). 1x1 constraints go into one diagonal block.
  int AddLmi(const Expr& e, const std::string& name);
  /// Minimize a 1x1 affine expression.
  void Minimize(const Expr& objective);

  int num_scalars() const { return num_scalars_; }
  /// SDPA-convention problem: LMI k becomes a dense block (or an entry of the
  /// shared diagonal block for 1x1 LMIs). Throws std::logic_error if an LMI is
  /// not symmetric (relative tolerance kSymmetryRelTol), std::length_error for
  /// 2^21 scalars or LMI rows or more. Each coefficient is the sum of its terms
  /// in the order the expressions hold them (the same bytes on every run).
  SdpProblem ToSdp() const;

  Eigen::MatrixXd Value(const Variable& v, const Eigen::VectorXd& x) const;
  /// The inverse of Value: writes value's scalars into x (a symmetric variable
  /// takes the symmetric part of value). Throws std::invalid_argument on a shape
  /// or size mismatch.
  void SetValue(const Variable& v, const Eigen::MatrixXd& value, Eigen::VectorXd* x) const;
  double ObjectiveValue(const Eigen::VectorXd& x) const;
  /// The dual matrix of LMI k from a result (r.Z in the layout of ToSdp()).
  Eigen::MatrixXd Dual(int k, const SdpResult& r) const;
  const std::string& LmiName(int k) const { return lmis_[k].name; }
  const std::string& VariableName(const Variable& v) const { return var_names_[v.id]; }

 private:
  struct Lmi {
    Expr e;
    std::string name;
  };
  Variable Add(int rows, int cols, bool sym, const std::string& name);
  std::vector<std::string> var_names_;
  std::vector<Variable> vars_;
  std::vector<Lmi> lmis_;
  Expr objective_;
  int num_scalars_ = 0;
};

/// Asymmetry |M_ij - M_ji| tolerated in an LMI, relative to its largest entry:
/// expressions built as He(.) or X + X^T are symmetric up to rounding in the
/// constant-matrix products, ~1e-15; anything above 1e-10 is a modeling error.
inline constexpr double kSymmetryRelTol = 1e-10;

}  // namespace hinfdob::lmi
