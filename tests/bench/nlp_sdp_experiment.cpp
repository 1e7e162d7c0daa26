#include "nlp_sdp_experiment.h"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>

#include "lmi/barrier_oracle.h"

namespace hinfdob::lmi {

namespace {

using Clock = std::chrono::steady_clock;

// The problem's block b alone (as block 0), for a per-block barrier oracle.
SdpProblem BlockProblem(const SdpProblem& p, int b) {
  SdpProblem q;
  q.block_sizes = {p.block_sizes[b]};
  q.c = p.c;
  q.F.resize(p.F.size());
  for (size_t i = 0; i < p.F.size(); ++i)
    for (const SdpEntry& e : p.F[i])
      if (e.block == b) q.F[i].push_back({0, e.row, e.col, e.value});
  if (!p.structure.empty()) q.structure = {p.structure[b]};
  return q;
}

class SdpNlp : public Ipopt::TNLP {
 public:
  SdpNlp(const SdpProblem& p, const Eigen::VectorXd& x0, double bound) : p_(p), x0_(x0), bound_(bound) {
    const int m = p.num_vars();
    for (int b = 0; b < p.num_blocks(); ++b) {
      if (p.IsDiagonal(b)) {
        // one linear constraint a^T x - f0 >= 0 per diagonal entry
        const int n = p.BlockDim(b);
        const size_t first = lin_.size();
        lin_.resize(first + n, {Eigen::VectorXd::Zero(m), 0.0});
        for (const SdpEntry& e : p.F[0])
          if (e.block == b) lin_[first + e.row].f0 += e.value;
        for (int i = 0; i < m; ++i)
          for (const SdpEntry& e : p.F[i + 1])
            if (e.block == b) lin_[first + e.row].a[i] += e.value;
      } else {
        dense_.push_back(b);
        sub_.push_back(BlockProblem(p, b));
      }
    }
    for (const SdpProblem& s : sub_) oracles_.emplace_back(s);
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = p_.num_vars();
    m = static_cast<Ipopt::Index>(dense_.size() + lin_.size());
    nnz_jac = n * m;
    nnz_h = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m, Ipopt::Number* gl,
                       Ipopt::Number* gu) override {
    for (int i = 0; i < n; ++i) xl[i] = -bound_, xu[i] = bound_;
    for (int j = 0; j < m; ++j) gl[j] = 0.0, gu[j] = 2e19;
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x)
      for (int i = 0; i < n; ++i) x[i] = x0_[i];
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = p_.c.dot(Eigen::Map<const Eigen::VectorXd>(x, n));
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number* g) override {
    for (int i = 0; i < n; ++i) g[i] = p_.c[i];
    return true;
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Number* g) override {
    if (!Update(n, x, new_x)) return false;
    for (size_t k = 0; k < dense_.size(); ++k) g[k] = gval_[k];
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    for (size_t j = 0; j < lin_.size(); ++j) g[dense_.size() + j] = lin_[j].a.dot(xv) - lin_[j].f0;
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (!values) {
      int k = 0;
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < n; ++i) iRow[k] = j, jCol[k] = i, ++k;
      return true;
    }
    if (!Update(n, x, new_x)) return false;
    int k = 0;
    for (size_t b = 0; b < dense_.size(); ++b) {
      const double s = gval_[b] / p_.BlockDim(dense_[b]);
      const Eigen::VectorXd& grad = oracles_[b].grad();  // -tr(W F_i)
      for (int i = 0; i < n; ++i) values[k++] = -s * grad[i];
    }
    for (const Lin& l : lin_)
      for (int i = 0; i < n; ++i) values[k++] = l.a[i];
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number, Ipopt::Index, const Ipopt::Number* lambda,
              bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (!values) {
      int k = 0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) iRow[k] = i, jCol[k] = j, ++k;
      return true;
    }
    if (!Update(n, x, new_x)) return false;
    Eigen::MatrixXd Hl = Eigen::MatrixXd::Zero(n, n);
    for (size_t b = 0; b < dense_.size(); ++b) {
      const double nb = p_.BlockDim(dense_[b]);
      const double s = lambda[b] * gval_[b] / nb;  // lambda <= 0 at a lower bound (Ipopt's sign)
      const Eigen::VectorXd& v = oracles_[b].grad();  // -v_b: the outer product is sign-free
      // grad^2 g_b = (g_b / n_b) (-H_b + v v^T / n_b)
      Hl.noalias() += s * (v * v.transpose() / nb - oracles_[b].Hessian());
    }
    int k = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) values[k++] = Hl(i, j);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index m, const Ipopt::Number*, const Ipopt::Number* lambda,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    lambda_ = Eigen::Map<const Eigen::VectorXd>(lambda, m);
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    return true;
  }

  // The dual from the multipliers: Z_b = (-lambda_b g_b / n_b) W_b at x.
  BlockMatrix Dual(const Eigen::VectorXd& x) {
    BlockMatrix Z(p_.num_blocks());
    Update(static_cast<int>(x.size()), x.data(), true);
    size_t lin = dense_.size();
    for (int b = 0, d = 0; b < p_.num_blocks(); ++b) {
      if (p_.IsDiagonal(b)) {
        Z[b] = Eigen::VectorXd(p_.BlockDim(b));
        for (int j = 0; j < p_.BlockDim(b); ++j) Z[b](j) = -lambda_[lin++];
      } else {
        Z[b] = (-lambda_[d] * gval_[d] / p_.BlockDim(b)) * oracles_[d].W()[0];
        ++d;
      }
    }
    return Z;
  }

  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  Eigen::VectorXd x_, lambda_;
  int iterations_ = 0;

 private:
  struct Lin {
    Eigen::VectorXd a;
    double f0;
  };
  bool Update(int n, const double* x, bool) {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    if (have_ && xv == xcur_) return ok_;
    xcur_ = xv;
    have_ = true;
    ok_ = true;
    gval_.resize(dense_.size());
    for (size_t b = 0; b < dense_.size() && ok_; ++b) {
      ok_ = oracles_[b].Evaluate(xcur_);
      if (ok_) gval_[b] = std::exp(-oracles_[b].phi() / p_.BlockDim(dense_[b]));  // phi = -log det
    }
    return ok_;
  }
  const SdpProblem& p_;
  Eigen::VectorXd x0_;
  double bound_;
  std::vector<int> dense_;
  std::deque<SdpProblem> sub_;
  std::deque<internal::BarrierOracle> oracles_;
  std::vector<Lin> lin_;
  Eigen::VectorXd xcur_, gval_;
  bool have_ = false, ok_ = false;
};

}  // namespace

SdpResult IpoptNlpSdpSolver::DoSolve(const SdpProblem& p, const SdpSolverOptions& opt, const SdpIterate& from) const {
  const auto start = Clock::now();
  const Eigen::VectorXd& x0 = from.x;
  // Phase I of the barrier solver: a strictly feasible start (or its certificate).
  SdpSolverOptions o1 = opt;
  o1.max_stages = 0;
  SdpResult r = IpoptSdpSolver().Solve(p, o1, x0);
  if (r.status != SdpStatus::kNotRun) return r;
  const int phase1 = r.iterations;
  Ipopt::SmartPtr<SdpNlp> nlp = new SdpNlp(p, r.x, opt.variable_bound);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto& ops = *app->Options();
  ops.SetIntegerValue("print_level", opt.ipopt_print_level);
  ops.SetStringValue("sb", "yes");
  ops.SetStringValue("mu_strategy", mu_strategy);
  ops.SetNumericValue("tol", opt.gap_tol);
  ops.SetIntegerValue("max_iter", opt.max_iterations);
  ops.SetNumericValue("max_cpu_time", opt.time_limit_s);
  ops.SetStringValue("linear_solver", "mumps");
  ops.SetNumericValue("bound_push", 1e-12);  // the start is strictly feasible: keep it
  ops.SetNumericValue("bound_frac", 1e-12);
  app->Initialize();
  app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  r = SdpResult();
  r.phase1_iterations = phase1;
  r.iterations = phase1 + nlp->iterations_;
  r.stages = 1;
  r.time_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (nlp->x_.size() == 0) {
    r.status = SdpStatus::kFailed;
    r.message = "ipopt returned no point";
    return r;
  }
  r.x = nlp->x_;
  r.X = EvaluateSlack(p, r.x);
  r.Z = nlp->Dual(r.x);
  r.primal_objective = p.c.dot(r.x);
  r.dual_objective = InnerWithF(p, 0, r.Z);
  r.dimacs = DimacsErrors(p, r.x, r.X, r.Z);
  r.has_pair = MinEigenvalue(p, r.X) > 0;
  double worst = 0;
  for (double e : r.dimacs) worst = std::max(worst, std::abs(e));
  r.gap = std::max(std::abs(r.dimacs[4]), r.dimacs[0]);
  r.status = !r.has_pair                           ? SdpStatus::kFailed
             : worst <= opt.dimacs_tol             ? SdpStatus::kOptimal
             : worst <= opt.inaccurate_gap_tol     ? SdpStatus::kInaccurate
                                                   : SdpStatus::kFeasible;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s: ipopt status %d, %d iterations, max DIMACS %.2g", ToString(r.status).c_str(),
                static_cast<int>(nlp->status_), nlp->iterations_, worst);
  r.message = buf;
  return r;
}

}  // namespace hinfdob::lmi
