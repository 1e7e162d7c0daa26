#include "lmi/ipopt_stage.h"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "lmi/newton.h"

namespace hinfdob::lmi::internal {

namespace {

using Ipopt::Index;
using Ipopt::Number;

// See StageTnlp::intermediate_callback: the Newton decrement is tested after
// steps that lowered the barrier function by less than this (delta ~ 1.4).
constexpr double kDecrementTestDecrease = 1.0;

// One centering problem: minimize c^T x / mu - log det X(x) with Ipopt.
class StageTnlp : public Ipopt::TNLP {
 public:
  // Ipopt works on xs with x = s .* xs, s_i = 1/sqrt(H_ii(x0)) (Jacobi scaling):
  // the barrier Hessian of control LMIs spans many decades on its diagonal, and
  // unscaled, MUMPS misreads its inertia and Ipopt adds regularization.
  StageTnlp(BarrierOracle& o, const Eigen::VectorXd& c, double mu, const Eigen::VectorXd& x0,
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
  BarrierOracle& o_;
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

}  // namespace

struct PathRunner::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

PathRunner::PathRunner(const SdpSolverOptions& o, Clock::time_point start)
    : impl_(std::make_unique<Impl>()), opt_(o), start_(start) {}

// The Ipopt application is made at the first centering: a solve that ends on
// the primal-dual method or damped Newton never pays for it.
void PathRunner::Initialize() {
  const SdpSolverOptions& o = opt_;
  impl_->app = IpoptApplicationFactory();
  auto& ops = *impl_->app->Options();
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
  impl_->app->Initialize();
}

PathRunner::~PathRunner() = default;

double PathRunner::Remaining() const {
  return opt_.time_limit_s - std::chrono::duration<double>(Clock::now() - start_).count();
}

StageOutcome PathRunner::Center(BarrierOracle& o, const Eigen::VectorXd& c, double mu, const Eigen::VectorXd& x0,
                                double delta_stop, int stop_var, double stop_below) {
  if (!Ipopt::IsValid(impl_->app)) Initialize();
  impl_->app->Options()->SetNumericValue("max_cpu_time", std::max(1e-3, Remaining()));
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(x0.size());
  if (o.Evaluate(x0)) {
    const Eigen::VectorXd d = o.Hessian().diagonal();
    for (Eigen::Index i = 0; i < d.size(); ++i)
      if (d[i] > 0 && std::isfinite(d[i])) scale[i] = 1.0 / std::sqrt(d[i]);
  }
  Ipopt::SmartPtr<StageTnlp> tnlp = new StageTnlp(o, c, mu, x0, scale, delta_stop, stop_var, stop_below);
  tnlp->set_divergence(opt_.divergence_bound);
  impl_->app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(tnlp)));
  StageOutcome out;
  out.x = tnlp->best().size() ? tnlp->best() : x0;
  out.iterations = tnlp->iterations();
  out.diverged = tnlp->diverged() || tnlp->status() == Ipopt::DIVERGING_ITERATES;
  return out;
}

}  // namespace hinfdob::lmi::internal
