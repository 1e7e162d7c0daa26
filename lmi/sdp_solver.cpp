#include "lmi/sdp_solver.h"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "lmi/barrier_oracle.h"
#include "lmi/primal_dual.h"

namespace hinfdob::lmi {

std::string ToString(SdpStatus s) {
  switch (s) {
    case SdpStatus::kNotRun: return "not run";
    case SdpStatus::kOptimal: return "optimal";
    case SdpStatus::kInaccurate: return "inaccurate";
    case SdpStatus::kFeasible: return "feasible";
    case SdpStatus::kInfeasible: return "infeasible";
    case SdpStatus::kUnbounded: return "unbounded";
    case SdpStatus::kFailed: return "failed";
  }
  return "?";
}

void SdpSolverOptions::Validate() const {
  auto bad = [](const char* k, const char* why) { throw std::invalid_argument(std::string(k) + ": " + why); };
  if (!(gap_tol > 0 && gap_tol < 1)) bad("gap_tol", "must be in (0, 1)");
  if (!(dimacs_tol > 0 && dimacs_tol < 1)) bad("dimacs_tol", "must be in (0, 1)");
  if (!(inaccurate_gap_tol >= gap_tol && inaccurate_gap_tol < 1)) bad("inaccurate_gap_tol", "must be in [gap_tol, 1)");
  if (!(mu_factor > 0 && mu_factor < 1)) bad("mu_factor", "must be in (0, 1)");
  if (!(centering_delta > 0 && centering_delta < 1)) bad("centering_delta", "must be in (0, 1)");
  if (!(divergence_bound > 1)) bad("divergence_bound", "must be > 1");
  if (!(variable_bound > 1 && variable_bound < divergence_bound)) bad("variable_bound", "must be in (1, divergence_bound)");
  if (max_iterations < 1) bad("max_iterations", "must be >= 1");
  if (max_stage_iterations < 1) bad("max_stage_iterations", "must be >= 1");
  if (!(time_limit_s > 0)) bad("time_limit_s", "must be > 0");
  if (!(initial_mu >= 0 && std::isfinite(initial_mu))) bad("initial_mu", "must be >= 0 and finite");
  if (max_stages < -1) bad("max_stages", "must be >= -1");
  if (!(memory_limit_bytes > 0)) bad("memory_limit_bytes", "must be > 0");
}

double EstimateSolverBytes(const SdpProblem& p) {
  double entries = 0, structure = 0;
  for (const auto& f : p.F) entries += static_cast<double>(f.size());
  for (const auto& bs : p.structure) {
    for (const auto& t : bs.terms) structure += static_cast<double>(t.L.size() + t.R.size());
    for (const auto& sc : bs.scalars) structure += static_cast<double>(sc.M.size());
  }
  return EstimateSolverBytes(p.num_vars(), p.block_sizes, entries) + 8 * structure;
}

double EstimateSolverBytes(double num_vars, const std::vector<int>& block_sizes, double entries) {
  // Per entry of the m x m Newton matrix: 4 dense copies of 8 bytes (ours, the
  // scaled one, the two factorizations), Ipopt's triplets and KKT copies and
  // MUMPS's dense factor with its workspace: 80 bytes, the measured peak per
  // entry rounded up (docs/benchmarks.md, "Memory estimate").
  constexpr double kNewtonBytesPerEntry = 80;
  constexpr double kBlockCopies = 10;
  constexpr double kBytesPerSparseEntry = 2 * sizeof(SdpEntry);  // the problem and its boxed copy
  const double m = num_vars + 1.0;  // + phase I's t
  double blocks = 0;
  for (int b : block_sizes) {
    const double n = std::abs(static_cast<double>(b));
    blocks += b < 0 ? n : n * n;
  }
  return kNewtonBytesPerEntry * m * m + kBlockCopies * 8 * blocks + kBytesPerSparseEntry * entries;
}

std::string FormatBytes(double bytes) {
  char b[64];
  if (bytes >= 1024.0 * 1024 * 1024)
    std::snprintf(b, sizeof b, "%.1f GiB", bytes / (1024.0 * 1024 * 1024));
  else
    std::snprintf(b, sizeof b, "%.1f MiB", bytes / (1024.0 * 1024));
  return b;
}

SdpResult SdpSolver::Solve(const SdpProblem& problem, const SdpSolverOptions& options,
                           const Eigen::VectorXd& x0) const {
  options.Validate();
  const double need = EstimateSolverBytes(problem);
  if (need > options.memory_limit_bytes) {
    SdpResult r;
    r.status = SdpStatus::kFailed;
    r.message = "problem too large: its dense storage needs about " + FormatBytes(need) + " (m = " +
                std::to_string(problem.num_vars()) + "), above the memory limit of " +
                FormatBytes(options.memory_limit_bytes);
    return r;
  }
  SdpProblem p = problem;
  p.Validate();
  if (x0.size() != 0 && x0.size() != p.num_vars())
    throw std::invalid_argument("SdpSolver::Solve: x0 has " + std::to_string(x0.size()) + " entries, m = " +
                                std::to_string(p.num_vars()));
  return DoSolve(p, options, x0);
}

namespace {

using Ipopt::Index;
using Ipopt::Number;
using Clock = std::chrono::steady_clock;

// Newton decrement of the final polishing centering (see DoSolve).
constexpr double kPolishDelta = 1e-3;
// See StageTnlp::intermediate_callback: the Newton decrement is tested after
// steps that lowered the barrier function by less than this (delta ~ 1.4).
constexpr double kDecrementTestDecrease = 1.0;
// Stages without a better certified pair after which the path stops: below
// mu ~ 1e-10 the dual residual of ill-conditioned problems stops improving.
constexpr int kStallStages = 3;
// See objective_stall_tol: the predicted gap n mu may exceed the stall
// tolerance by this factor (the stage that still gains has n mu about 5x its
// gain; the ones after it gain orders of magnitude less; docs/benchmarks.md).
constexpr double kStallGapFactor = 10.0;


// Newton quantities at the current point of a stage.
struct NewtonInfo {
  Eigen::VectorXd g;   // gradient of c^T x / mu - log det X
  Eigen::VectorXd dx;  // -H^-1 g
  double delta = std::numeric_limits<double>::infinity();  // sqrt(g^T H^-1 g)
  bool ok = false;
};

// H^-1 v for the barrier Hessian at the oracle's point: Jacobi-scaled LDLT with
// two steps of iterative refinement (control LMIs give cond(H) ~ 1e12 and more,
// and the Newton step decides how well F_i . Z = c_i holds). Empty on failure.
Eigen::VectorXd SolveHessian(internal::BarrierOracle& o, const Eigen::VectorXd& v) {
  const Eigen::MatrixXd& H = o.Hessian();
  const Eigen::VectorXd d = H.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Hs = d.asDiagonal() * H * d.asDiagonal();
  // Blocked Cholesky first (H is positive definite unless rounding says
  // otherwise; Eigen's LDLT is unblocked, 5-10x slower at m ~ 1000), LDLT if it fails.
  auto refine = [&](const auto& f) -> Eigen::VectorXd {
    Eigen::VectorXd y = d.cwiseProduct(f.solve(d.cwiseProduct(v)));
    for (int k = 0; k < 2; ++k) y += d.cwiseProduct(f.solve(d.cwiseProduct(v - H * y)));
    if (!y.allFinite()) return {};
    return y;
  };
  Eigen::LLT<Eigen::MatrixXd> llt(Hs);
  if (llt.info() == Eigen::Success) return refine(llt);
  Eigen::LDLT<Eigen::MatrixXd> ldlt(Hs);
  if (ldlt.info() != Eigen::Success) return {};
  return refine(ldlt);
}

NewtonInfo Newton(internal::BarrierOracle& o, const Eigen::VectorXd& c, double mu) {
  NewtonInfo n;
  n.g = c / mu + o.grad();
  const Eigen::VectorXd y = SolveHessian(o, n.g);
  if (y.size() == 0) return n;
  n.dx = -y;
  n.delta = std::sqrt(std::max(0.0, n.g.dot(y)));
  n.ok = true;
  return n;
}

// Z = mu (W - W dX W), dX = sum dx_i F_i.
BlockMatrix CorrectedDual(const SdpProblem& p, const internal::BarrierOracle& o, const Eigen::VectorXd& dx,
                          double mu) {
  const BlockMatrix dX = LinearPart(p, dx);
  BlockMatrix Z(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) {
    const Eigen::MatrixXd& W = o.W()[b];
    if (p.IsDiagonal(b)) {
      Z[b] = mu * (W - W.cwiseProduct(dX[b]).cwiseProduct(W));
    } else {
      Eigen::MatrixXd z = mu * (W - W * dX[b] * W);
      Z[b] = 0.5 * (z + z.transpose());
    }
  }
  return Z;
}

// One centering problem: minimize c^T x / mu - log det X(x) with Ipopt.
class StageTnlp : public Ipopt::TNLP {
 public:
  // Ipopt works on xs with x = s .* xs, s_i = 1/sqrt(H_ii(x0)) (Jacobi scaling):
  // the barrier Hessian of control LMIs spans many decades on its diagonal, and
  // unscaled, MUMPS misreads its inertia and Ipopt adds regularization.
  StageTnlp(internal::BarrierOracle& o, const Eigen::VectorXd& c, double mu, const Eigen::VectorXd& x0,
            const Eigen::VectorXd& scale, double delta_stop, int stop_var, double stop_below)
      : o_(o), c_(c), mu_(mu), x_(x0), s_(scale), delta_stop_(delta_stop), stop_var_(stop_var),
        stop_below_(stop_below) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = static_cast<Index>(c_.size());
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index, Number*, Number*) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = -1e19;  // Ipopt's "no bound"
      xu[i] = 1e19;
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = x_[i] / s_[i];
    return true;
  }
  bool eval_f(Index n, const Number* x, bool new_x, Number& f) override {
    if (!Load(n, x, new_x)) return false;
    f = c_.dot(cur_) / mu_ + o_.phi();
    return std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* g) override {
    if (!Load(n, x, new_x)) return false;
    for (Index i = 0; i < n; ++i) g[i] = s_[i] * (c_[i] / mu_ + o_.grad()[i]);
    last_grad_x_ = cur_;
    have_grad_ = true;
    return true;
  }
  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override { return true; }
  bool eval_h(Index n, const Number* x, bool new_x, Number obj_factor, Index, const Number*, bool, Index,
              Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      Index k = 0;
      for (Index i = 0; i < n; ++i)
        for (Index j = 0; j <= i; ++j) {
          iRow[k] = i;
          jCol[k] = j;
          ++k;
        }
      return true;
    }
    if (!Load(n, x, new_x)) return false;
    const Eigen::MatrixXd& H = o_.Hessian();
    Index k = 0;
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j <= i; ++j) values[k++] = obj_factor * s_[i] * H(i, j) * s_[j];
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index, Number obj_value, Number, Number, Number, Number, Number,
                             Number, Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    ++iterations_;
    if (!have_grad_) return true;
    if (last_grad_x_.lpNorm<Eigen::Infinity>() > divergence_) {
      diverged_ = true;
      best_ = last_grad_x_;
      return false;
    }
    // Phase I: any point with t < stop_below is good enough.
    if (stop_var_ >= 0 && last_grad_x_[stop_var_] < stop_below_) {
      best_ = last_grad_x_;
      stopped_ = true;
      return false;
    }
    // The stopping test costs a factorization of H: only near the center,
    // where the last step lowered the barrier function by less than
    // kDecrementTestDecrease (a Newton step from decrement delta lowers it by
    // about delta^2 / 2 there; a late test costs one more Ipopt iteration).
    const double decrease = prev_obj_ - obj_value;
    prev_obj_ = obj_value;
    if (!(decrease < kDecrementTestDecrease)) return true;
    if (!o_.Evaluate(last_grad_x_)) return true;
    cur_ = last_grad_x_;
    const NewtonInfo ni = Newton(o_, c_, mu_);
    if (ni.ok && ni.delta <= delta_stop_) {
      best_ = last_grad_x_;
      stopped_ = true;
      return false;
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    if (!stopped_ && !diverged_) best_ = s_.cwiseProduct(Eigen::Map<const Eigen::VectorXd>(x, n));
  }

  void set_divergence(double d) { divergence_ = d; }
  const Eigen::VectorXd& best() const { return best_; }
  bool diverged() const { return diverged_; }
  int iterations() const { return iterations_; }
  Ipopt::SolverReturn status() const { return status_; }

 private:
  bool Load(Index n, const Number* x, bool new_x) {
    const Eigen::VectorXd xv = s_.cwiseProduct(Eigen::Map<const Eigen::VectorXd>(x, n));
    if (!new_x && loaded_ok_ && cur_.size() == n && cur_ == xv) return true;
    cur_ = xv;
    loaded_ok_ = o_.Evaluate(cur_);
    return loaded_ok_;
  }
  internal::BarrierOracle& o_;
  Eigen::VectorXd c_;
  double mu_;
  Eigen::VectorXd x_, s_, cur_, last_grad_x_, best_;
  bool loaded_ok_ = false, have_grad_ = false, stopped_ = false, diverged_ = false;
  double delta_stop_;
  int stop_var_;
  double stop_below_;
  double divergence_ = 1e12;
  double prev_obj_ = std::numeric_limits<double>::infinity();
  int iterations_ = 0;
  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
};

struct StageOutcome {
  Eigen::VectorXd x;
  int iterations = 0;
  bool diverged = false;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;
};

class PathRunner {
 public:
  PathRunner(const SdpSolverOptions& o, Clock::time_point start) : opt_(o), start_(start) {
    app_ = IpoptApplicationFactory();
    auto& ops = *app_->Options();
    ops.SetIntegerValue("print_level", o.ipopt_print_level);
    ops.SetStringValue("sb", "yes");
    ops.SetStringValue("hessian_approximation", "exact");
    ops.SetStringValue("nlp_scaling_method", "none");
    ops.SetNumericValue("tol", 1e-12);
    ops.SetNumericValue("acceptable_tol", 1e-10);
    ops.SetIntegerValue("max_iter", o.max_stage_iterations);
    // Ipopt sees scaled variables; divergence is judged on x in the callback.
    ops.SetNumericValue("diverging_iterates_tol", 1e20);
    ops.SetStringValue("linear_solver", "mumps");
    if (!o.mumps_scaling) ops.SetIntegerValue("mumps_scaling", 0);
    app_->Initialize();
  }

  double Remaining() const {
    return opt_.time_limit_s - std::chrono::duration<double>(Clock::now() - start_).count();
  }

  StageOutcome Center(internal::BarrierOracle& o, const Eigen::VectorXd& c, double mu, const Eigen::VectorXd& x0,
                      double delta_stop, int stop_var = -1, double stop_below = 0.0) {
    app_->Options()->SetNumericValue("max_cpu_time", std::max(1e-3, Remaining()));
    Eigen::VectorXd scale = Eigen::VectorXd::Ones(x0.size());
    if (o.Evaluate(x0)) {
      const Eigen::VectorXd d = o.Hessian().diagonal();
      for (Eigen::Index i = 0; i < d.size(); ++i)
        if (d[i] > 0 && std::isfinite(d[i])) scale[i] = 1.0 / std::sqrt(d[i]);
    }
    Ipopt::SmartPtr<StageTnlp> tnlp = new StageTnlp(o, c, mu, x0, scale, delta_stop, stop_var, stop_below);
    tnlp->set_divergence(opt_.divergence_bound);
    app_->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(tnlp)));
    StageOutcome out;
    out.x = tnlp->best().size() ? tnlp->best() : x0;
    out.iterations = tnlp->iterations();
    out.diverged = tnlp->diverged() || tnlp->status() == Ipopt::DIVERGING_ITERATES;
    out.status = tnlp->status();
    return out;
  }

 private:
  const SdpSolverOptions& opt_;
  Clock::time_point start_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

// The predictor: from the center x(mu), a step along the central path's
// tangent x'(mu) = H^-1 c / mu^2 (from c / mu + grad phi(x(mu)) = 0) to where
// the path is at mu_next, shortened by halves until X stays positive definite
// and then to kPredictorFraction of that, so the corrector (Ipopt's centering
// at mu_next) starts near its center instead of at the old one.
constexpr double kPredictorFraction = 0.9;
Eigen::VectorXd PredictAlongPath(internal::BarrierOracle& o, const Eigen::VectorXd& c, const Eigen::VectorXd& x,
                                 double mu, double mu_next) {
  if (!o.Evaluate(x)) return x;
  const Eigen::VectorXd hc = SolveHessian(o, c);
  if (hc.size() == 0 || !hc.allFinite()) return x;
  const Eigen::VectorXd dx = ((mu_next - mu) / (mu * mu)) * hc;
  double alpha = 1.0;
  for (int k = 0; k < 30; ++k, alpha *= 0.5)
    if (o.Evaluate(x + alpha * dx)) break;
  if (alpha < 1.0) alpha *= kPredictorFraction;
  const Eigen::VectorXd y = x + alpha * dx;
  if (!o.Evaluate(y)) {
    o.Evaluate(x);
    return x;
  }
  return y;
}

// The most central barrier parameter for a given x: mu minimizing the Newton
// decrement ||c/mu + grad phi||_{H^-1}, i.e. 1/mu = -(c' H^-1 grad phi)/(c' H^-1 c).
// When the barrier gradient points along c (the minimizer is at mu < 0), any
// large mu is central enough: fall back to balancing the gradient norms.
double InitialMu(const Eigen::VectorXd& c, internal::BarrierOracle& o, int n_total) {
  const double cn = c.norm();
  if (cn == 0.0) return 1.0;
  const Eigen::VectorXd hc = SolveHessian(o, c);
  if (hc.size()) {
    const double cc = c.dot(hc), cg = o.grad().dot(hc);
    if (cc > 0 && cg < 0 && std::isfinite(cc / -cg)) return cc / -cg;
  }
  const double gb = o.grad().norm();
  return gb > 0 ? cn / gb : cn / std::max(1, n_total);
}

// The problem with a box |x_i| <= B appended as one diagonal block of size 2m.
// Barrier centering problems have no minimizer when the feasible set has a
// recession direction orthogonal to c (the iterates drift to |x| ~ 1e10 on
// hinf1 and lose all digits of X(x) to cancellation); the box removes such
// directions. It is inactive at the optimum unless the SDP is unbounded or its
// optimal face is unbounded, which the result then reports.
SdpProblem WithBox(const SdpProblem& p, double B) {
  const int m = p.num_vars();
  SdpProblem q = p;
  const int box = p.num_blocks();
  q.block_sizes.push_back(-2 * m);
  if (!q.structure.empty()) q.structure.emplace_back();
  for (int i = 0; i < m; ++i) {
    q.F[i + 1].push_back({box, 2 * i, 2 * i, -1.0});
    q.F[i + 1].push_back({box, 2 * i + 1, 2 * i + 1, 1.0});
    q.F[0].push_back({box, 2 * i, 2 * i, -B});
    q.F[0].push_back({box, 2 * i + 1, 2 * i + 1, -B});
  }
  q.Validate();
  return q;
}

// Phase I: variables (x, t), minimize t subject to X(x) + t I PSD and t + T >= 0.
SdpProblem PhaseOneProblem(const SdpProblem& p, double T) {
  const int m = p.num_vars();
  SdpProblem q;
  q.block_sizes = p.block_sizes;
  q.block_sizes.push_back(-1);
  const int tb = p.num_blocks();
  q.c = Eigen::VectorXd::Zero(m + 1);
  q.c[m] = 1.0;
  q.F = p.F;
  q.F[0].push_back({tb, 0, 0, -T});
  if (!p.structure.empty()) {  // t I in every structured block
    q.structure = p.structure;
    for (int b = 0; b < p.num_blocks(); ++b)
      if (!q.structure[b].empty())
        q.structure[b].scalars.push_back({m, Eigen::MatrixXd::Identity(p.BlockDim(b), p.BlockDim(b))});
    q.structure.emplace_back();
  }
  std::vector<SdpEntry> ident;
  for (int b = 0; b < p.num_blocks(); ++b)
    for (int k = 0; k < p.BlockDim(b); ++k) ident.push_back({b, k, k, 1.0});
  ident.push_back({tb, 0, 0, 1.0});
  q.F.push_back(ident);
  q.Validate();
  return q;
}

double MaxEigF0(const SdpProblem& p) {
  const BlockMatrix F0 = EvaluateSlack(p, Eigen::VectorXd::Zero(p.num_vars()));  // = -F_0
  double lo = MinEigenvalue(p, F0);
  return -lo;  // lambda_max(F_0)
}

}  // namespace

SdpResult IpoptSdpSolver::DoSolve(const SdpProblem& orig, const SdpSolverOptions& opt,
                                  const Eigen::VectorXd& x0) const {
  const auto start = Clock::now();
  SdpResult r;
  const int m = orig.num_vars();
  const int nb0 = orig.num_blocks();
  const SdpProblem p = WithBox(orig, opt.variable_bound);
  const int ntot = p.TotalDim();
  PathRunner runner(opt, start);
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  char buf[512];

  Eigen::VectorXd x = x0.size() == m ? x0 : Eigen::VectorXd::Zero(m);
  internal::BarrierOracle oracle(p);

  // ---- The primal-dual phase: infeasible-start Nesterov-Todd steps from
  // CSDP's point, or from x0 with the most central dual when x0 is strictly
  // feasible. A certified pair within tolerance is the answer. Otherwise
  // phase I and the barrier path below start afresh (they certify
  // infeasibility and unboundedness, and reach what ill-conditioned problems
  // allow), and the better of the two pairs is reported. Feasibility problems
  // (c = 0) want the analytic center, and callers continuing a path
  // (max_stages, initial_mu) want the barrier path's stages: both skip it.
  const bool try_primal_dual = opt.primal_dual && !p.c.isZero() && opt.max_stages < 0 && opt.initial_mu == 0.0;
  internal::PrimalDualOutcome pd;
  if (try_primal_dual) {
    internal::PrimalDualStart start = internal::CsdpStart(p, nb0);
    if (x0.size() == m && oracle.Evaluate(x0)) {
      const double mu0 = InitialMu(p.c, oracle, ntot);
      start.x = x0;
      start.X = oracle.X();
      start.Z = oracle.W();
      for (auto& z : start.Z) z *= mu0;
    }
    internal::PrimalDualSettings ps;
    ps.gap_tol = opt.gap_tol;
    ps.dimacs_tol = opt.dimacs_tol;
    ps.max_iterations = opt.max_iterations;
    ps.remaining = [&] { return runner.Remaining(); };
    ps.verbose = opt.verbose;
    pd = internal::RunPrimalDual(oracle, orig, start, ps);
    r.iterations += pd.iterations;
    r.primal_dual_iterations = pd.iterations;
    if (opt.verbose && !pd.converged) std::fprintf(stderr, "primal-dual phase stopped: %s\n", pd.stop.c_str());
    if (pd.converged) {
      x = pd.best_x;
    } else if ((r.iterations >= opt.max_iterations || runner.Remaining() <= 0) && pd.lowest_x.size()) {
      // The budget went to this phase: report what it has (its pair, or its
      // best strictly feasible point), not phase I's failure to start.
      x = pd.has_pair ? pd.best_x : pd.lowest_x;
      r.x_lowest = pd.lowest_x;
    }
  }

  // ---- Phase I: a strictly feasible start.
  if (!oracle.Evaluate(x)) {
    // Phase I from x: t0 above the most negative eigenvalue of X(x) (scale from F_0).
    const double lmax = MaxEigF0(orig);
    const double lneg = -MinEigenvalue(p, EvaluateSlack(p, x));
    const double scale = 1.0 + std::abs(lmax);
    // Phase I ends at a point with t < -margin, X(x) >= |t| I there.
    const double margin = 1e-8 * scale;
    const SdpProblem q = PhaseOneProblem(p, scale);
    internal::BarrierOracle o1(q);
    Eigen::VectorXd y(m + 1);
    y.head(m) = x;
    y[m] = std::max(lneg, 0.0) + 1.0 + 0.1 * std::abs(lmax);
    bool found = false, certified_infeasible = false, box_limited = false;
    BlockMatrix cert;
    double cert_bound = -std::numeric_limits<double>::infinity();
    double last_t = y[m];
    if (o1.Evaluate(y)) {
      double mu = InitialMu(q.c, o1, q.TotalDim());
      for (int stage = 0; stage < 60 && r.iterations < opt.max_iterations && runner.Remaining() > 0; ++stage) {
        const StageOutcome so = runner.Center(o1, q.c, mu, y, opt.centering_delta, m, -0.5 * scale);
        r.iterations += so.iterations;
        r.phase1_iterations += so.iterations;
        y = so.x;
        if (!o1.Evaluate(y)) break;
        last_t = y[m];
        if (y[m] < -0.5 * scale) {
          found = true;
          break;
        }
        const NewtonInfo ni = Newton(o1, q.c, mu);
        if (ni.ok && ni.delta < 1.0) {
          const BlockMatrix Z = CorrectedDual(q, o1, ni.dx, mu);
          const double bound = InnerWithF(q, 0, Z);  // min t over the box >= bound
          // A thin feasible set: t is negative and close to its bound; stop at this center.
          if (y[m] < -margin && y[m] - bound <= 0.5 * std::abs(y[m])) {
            found = true;
            break;
          }
          if (bound > margin) {
            // Infeasible within the box. A Farkas certificate for the original
            // problem needs the box multipliers (they enter the bound as -B sum z,
            // about 2 m mu) to be negligible: keep reducing mu until they are.
            const double box_part = opt.variable_bound * Z[nb0].sum();
            BlockMatrix Y(Z.begin(), Z.begin() + nb0);
            double tr = 0.0;
            for (int b = 0; b < nb0; ++b) tr += orig.IsDiagonal(b) ? Y[b].sum() : Y[b].trace();
            if (box_part <= 1e-6 * bound && tr > 0) {
              for (auto& blk : Y) blk /= tr;
              cert = Y;
              cert_bound = InnerWithF(orig, 0, Y);
              certified_infeasible = cert_bound > 0;
              break;
            }
            box_limited = true;
          }
        }
        mu *= opt.mu_factor;
      }
    }
    if (found) x = y.head(m);
    // Phase I did not start the path, but the primal-dual phase had a strictly
    // feasible point: the path starts there (a feasible point is never dropped).
    if ((!found || !oracle.Evaluate(x)) && !certified_infeasible && pd.lowest_x.size() &&
        oracle.Evaluate(pd.lowest_x)) {
      x = pd.lowest_x;
      found = true;
    }
    if (!found || !oracle.Evaluate(x)) {
      r.time_s = elapsed();
      if (certified_infeasible) {
        r.status = SdpStatus::kInfeasible;
        r.infeasibility_certificate = cert;
        const Eigen::VectorXd res = ApplyAdjoint(orig, cert);
        std::snprintf(buf, sizeof buf,
                      "infeasible: Farkas certificate Y (trace 1, |F_i.Y| <= %.2g) with F_0.Y = %.3g > 0",
                      res.size() ? res.cwiseAbs().maxCoeff() : 0.0, cert_bound);
      } else if (box_limited) {
        r.status = SdpStatus::kFailed;
        std::snprintf(buf, sizeof buf, "no feasible point with |x_i| <= %.3g (variable_bound)",
                      opt.variable_bound);
      } else {
        r.status = SdpStatus::kFailed;
        std::snprintf(buf, sizeof buf, "no strictly feasible point found (phase I: t = %.3g after %d iterations)",
                      last_t, r.phase1_iterations);
      }
      r.message = buf;
      return r;
    }
  }

  // A result with a primal point and no certified pair.
  auto primal_only = [&](SdpStatus status, const std::string& message) {
    r.time_s = elapsed();
    r.status = status;
    r.x = x;
    r.X = EvaluateSlack(orig, x);
    r.primal_objective = orig.c.dot(x);
    r.gap = std::numeric_limits<double>::infinity();
    r.message = message;
    return r;
  };

  // ---- Phase II: the central path.
  double mu = opt.initial_mu > 0 ? opt.initial_mu : InitialMu(p.c, oracle, ntot);
  r.next_mu = mu;
  if (opt.max_stages == 0)
    return primal_only(SdpStatus::kNotRun, "stopped before phase II (max_stages = 0): a strictly feasible point");
  BlockMatrix bestZ;
  Eigen::VectorXd bestx;
  double best_gap = std::numeric_limits<double>::infinity();
  bool certified = false, stopped_on_objective = false;
  std::string stop_reason;
  // No objective (c = 0): a feasibility problem whose answer is the analytic
  // center. mu does not change the centering problem then, so the first
  // centered stage is the answer: later stages would re-center the same
  // function at ever smaller mu.
  const bool feasibility = p.c.isZero();
  bool centered_feasible = false;
  double centered_delta = 0.0;
  int stalled = 0;
  // The current center, centered once more to kPolishDelta at the current mu,
  // and its Newton quantities (ok: the polished point is strictly feasible).
  struct Polished {
    bool ok = false;
    Eigen::VectorXd x;
    NewtonInfo newton;
  };
  auto polish = [&]() {
    Polished out;
    const StageOutcome po = runner.Center(oracle, p.c, mu, x, kPolishDelta);
    r.iterations += po.iterations;
    out.x = po.x;
    out.ok = oracle.Evaluate(po.x);
    if (out.ok) out.newton = Newton(oracle, p.c, mu);
    return out;
  };
  for (int stage = 0; !pd.converged && r.iterations < opt.max_iterations; ++stage) {
    r.stages = stage + 1;
    const StageOutcome so = runner.Center(oracle, p.c, mu, x, opt.centering_delta);
    r.iterations += so.iterations;
    x = so.x;
    if (!oracle.Evaluate(x)) break;
    r.stage_x.push_back(x);
    const double obj_before = r.x_lowest.size() ? p.c.dot(r.x_lowest) : std::numeric_limits<double>::infinity();
    if (r.x_lowest.size() == 0 || p.c.dot(x) < obj_before) r.x_lowest = x;
    // A stage that gains less than objective_stall_tol counts as the end of the
    // path only where the path itself says little is left: at a centered point
    // the gap is ~ n mu, so n mu must be within kStallGapFactor of the
    // tolerance (a stage that failed to move early on is not convergence).
    const double stall_scale = opt.objective_stall_tol * (1.0 + std::abs(obj_before));
    const bool objective_stalled = opt.objective_stall_tol > 0 && !p.c.isZero() && std::isfinite(obj_before) &&
                                   obj_before - p.c.dot(r.x_lowest) < stall_scale &&
                                   ntot * mu < kStallGapFactor * stall_scale;
    const NewtonInfo ni = Newton(oracle, p.c, mu);
    if (ni.ok && ni.delta < 1.0) {
      BlockMatrix Z = CorrectedDual(p, oracle, ni.dx, mu);
      const double pobj = p.c.dot(x), dobj = InnerWithF(p, 0, Z);
      const double gap = (pobj - dobj) / (1.0 + std::abs(pobj) + std::abs(dobj));
      if (opt.verbose) {
        const Eigen::MatrixXd& H = oracle.Hessian();
        // H is symmetric: its eigenvalues, far cheaper than a Jacobi SVD.
        const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H, Eigen::EigenvaluesOnly)
                                       .eigenvalues().cwiseAbs();
        std::fprintf(stderr, "stage %d its %d obj %.9g mu %.3e delta %.3e gap %.3e res %.3e cond(H) %.3e |x| %.3e lminZ %.3e\n",
                     stage, so.iterations, pobj, mu, ni.delta, gap, (ApplyAdjoint(p, Z) - p.c).norm(),
                     ev.maxCoeff() / ev.minCoeff(), x.cwiseAbs().maxCoeff(),
                     MinEigenvalue(p, Z));
      }
      // Merit of a pair: the worse of |relative gap| and the relative dual
      // residual (rounding in Z shows as a residual and a negative gap).
      // Measured on the original problem (without the box block), as reported.
      const double merit = internal::Merit(orig, x, Z);
      if (feasibility) {
        best_gap = merit;
        bestZ = Z;
        bestx = x;
        certified = centered_feasible = true;
        centered_delta = ni.delta;
        // Center tightly once (the point is what the caller wants; delta < 1/2
        // can leave it far along flat directions of an ill-conditioned barrier).
        const Polished po = polish();
        if (po.ok) {
          bestx = po.x;
          if (po.newton.ok) {
            centered_delta = po.newton.delta;
            if (po.newton.delta < 1.0) bestZ = CorrectedDual(p, oracle, po.newton.dx, mu);
          }
        }
        break;
      }
      if (merit < best_gap) {
        best_gap = merit;
        bestZ = Z;
        bestx = x;
        certified = true;
        stalled = 0;
      } else if (++stalled >= kStallStages) {
        // the residual floor of this problem's conditioning is reached
        stop_reason = "no better pair in " + std::to_string(kStallStages) + " stages (the conditioning's residual floor)";
        break;
      }
      if (merit <= opt.gap_tol) {
        // Polish: center tightly at this mu; a smaller Newton step leaves less
        // rounding in Z (its dual residual is what limits DIMACS err1 here).
        const Polished po = polish();
        if (po.ok && po.newton.ok && po.newton.delta < 1.0) {
          BlockMatrix Zp = CorrectedDual(p, oracle, po.newton.dx, mu);
          const double pm = internal::Merit(orig, po.x, Zp);
          if (pm < best_gap) {
            bestZ = Zp;
            bestx = po.x;
            best_gap = pm;
          }
        }
        break;
      }
      // next mu from the measured gap (at the center gap = mu * n)
      // (a rounding-polluted pair can show pobj <= dobj: then just reduce mu)
      const double measured = (pobj - dobj) / ntot;
      const double mu_next = (measured > 0 ? std::min(mu, measured) : mu) * opt.mu_factor;
      if (opt.predictor) x = PredictAlongPath(oracle, p.c, x, mu, mu_next);
      mu = mu_next;
    } else {
      if (opt.verbose)
        std::fprintf(stderr, "stage %d its %d obj %.9g mu %.3e not centered (Newton decrement %.3g)\n", stage,
                     so.iterations, p.c.dot(x), mu, ni.ok ? ni.delta : -1.0);
      if (certified && ++stalled >= kStallStages) {
        stop_reason = "no centered point in " + std::to_string(kStallStages) + " stages";
        break;
      }
      mu *= std::sqrt(opt.mu_factor);  // not centered: reduce gently
    }
    r.next_mu = mu;
    if (opt.max_stages > 0 && r.stages >= opt.max_stages) break;
    if (runner.Remaining() <= 0) {
      stop_reason = "time limit";
      break;
    }
    if (objective_stalled && certified) {
      stopped_on_objective = true;
      break;
    }
  }
  if (stop_reason.empty() && r.iterations >= opt.max_iterations) stop_reason = "iteration limit";
  if (pd.has_pair && pd.best_merit < best_gap) {
    best_gap = pd.best_merit;
    bestZ = pd.best_Z;
    bestx = pd.best_x;
    certified = true;
    if (r.x_lowest.size() == 0 || p.c.dot(bestx) < p.c.dot(r.x_lowest)) r.x_lowest = bestx;
  }
  if (!certified) {
    // The lowest strictly feasible iterate (the phase I point when no stage centered).
    if (r.x_lowest.size()) x = r.x_lowest;
    if (!oracle.Evaluate(x))
      return primal_only(SdpStatus::kFailed, "no strictly feasible point kept (the path left the cone)");
    char msg[320];
    std::snprintf(msg, sizeof msg,
                  "feasible: a strictly feasible point with objective %.10g, no certified dual (Newton decrement "
                  "never below 1)%s%s",
                  orig.c.dot(x), stop_reason.empty() ? "" : ": ", stop_reason.c_str());
    r.reason = stop_reason.empty() ? "no centered point reached" : stop_reason;
    return primal_only(SdpStatus::kFeasible, msg);
  }
  r.time_s = elapsed();
  // Back to the original problem: drop the box block.
  r.x = bestx;
  r.X = EvaluateSlack(orig, bestx);
  r.Z.assign(bestZ.begin(), bestZ.begin() + nb0);
  r.primal_objective = orig.c.dot(bestx);
  r.dual_objective = InnerWithF(orig, 0, r.Z);
  r.has_pair = true;
  r.gap = best_gap;
  r.dimacs = DimacsErrors(orig, bestx, r.X, r.Z);
  double worst = 0.0;
  for (double e : r.dimacs) worst = std::max(worst, std::abs(e));
  const double xmax = bestx.size() ? bestx.cwiseAbs().maxCoeff() : 0.0;
  const bool box_active = xmax > 0.1 * opt.variable_bound;
  if (box_active && p.c.dot(bestx) < -1e-3 * opt.variable_bound) {
    r.status = SdpStatus::kUnbounded;
    r.direction = bestx / bestx.norm();
    std::snprintf(buf, sizeof buf, "unbounded: the objective decreases to %.3g at the variable bound |x_i| = %.3g",
                  r.primal_objective, xmax);
    r.message = buf;
    return r;
  }
  if (centered_feasible) {
    // The dual pair of a feasibility problem certifies nothing asked for; what
    // is asked (a strictly feasible, centered x) holds.
    r.status = SdpStatus::kOptimal;
    std::snprintf(buf, sizeof buf,
                  "optimal: analytic center (no objective), Newton decrement %.3g, %d stages, %d Newton iterations",
                  centered_delta, r.stages, r.iterations);
    r.message = buf;
    return r;
  }
  if (worst <= opt.dimacs_tol) {
    r.status = SdpStatus::kOptimal;
  } else if (best_gap <= opt.inaccurate_gap_tol && worst <= opt.inaccurate_gap_tol) {
    r.status = SdpStatus::kInaccurate;
  } else {
    r.status = SdpStatus::kFeasible;  // x is strictly feasible: an upper bound with a (loose) certificate
  }
  if (stopped_on_objective)
    stop_reason = "stopped: the objective fell by less than objective_stall_tol in a stage";
  if (box_active) stop_reason = "variable bound active: the optimal face looks unbounded" +
                                (stop_reason.empty() ? std::string() : "; " + stop_reason);
  if (r.status != SdpStatus::kOptimal) r.reason = stop_reason.empty() ? "the accuracy did not improve further" : stop_reason;
  std::snprintf(buf, sizeof buf, "%s: objective %.10g, relative gap %.3g, max DIMACS error %.3g, %d stages, %d Newton iterations",
                ToString(r.status).c_str(), r.primal_objective, best_gap, worst, r.stages, r.iterations);
  if (try_primal_dual)
    std::snprintf(buf + std::strlen(buf), sizeof buf - std::strlen(buf), " (%d primal-dual)", r.primal_dual_iterations);
  r.message = buf;
  if (!r.reason.empty()) r.message += " (" + r.reason + ")";
  if (r.status != SdpStatus::kOptimal && try_primal_dual && !pd.converged)
    r.message += "; the primal-dual phase stopped after " + std::to_string(r.primal_dual_iterations) +
                 " iterations: " + pd.stop;
  if (r.reason.empty() && box_active) r.message += " (|x| near the variable bound: the optimal face may be unbounded)";
  return r;
}

}  // namespace hinfdob::lmi
