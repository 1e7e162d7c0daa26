#include "lmi/sdp_trace.h"

#include <cstdio>

namespace hinfdob::lmi::internal {

void SdpTrace::PrimalDualIteration(int k, double obj, double dual, double mu, double primal_res, double dual_res,
                                   double best_merit) const {
  if (!on_) return;
  std::fprintf(stderr, "  pd %d obj %.10g dual %.10g mu %.3e primal res %.3e dual res %.3e best merit %.3e\n", k, obj,
               dual, mu, primal_res, dual_res, best_merit);
}

void SdpTrace::PrimalDualStep(double sigma, double alpha_p, double alpha_d, double alpha_p_pred,
                              double alpha_d_pred) const {
  if (!on_) return;
  std::fprintf(stderr, "     sigma %.3e alpha_p %.3e alpha_d %.3e (predictor %.3e %.3e)\n", sigma, alpha_p, alpha_d,
               alpha_p_pred, alpha_d_pred);
}

void SdpTrace::PrimalDualStopped(const std::string& why) const {
  if (on_) std::fprintf(stderr, "primal-dual phase stopped: %s\n", why.c_str());
}

void SdpTrace::PrimalDualLeastSquares(int k, double miss, double dual_res, const char* refused) const {
  if (!on_) return;
  if (refused)
    std::fprintf(stderr, "     least-squares Newton system refused at iteration %d (%s)\n", k, refused);
  else
    std::fprintf(stderr, "     least-squares Newton system from iteration %d: the dual step missed |r_d| = %.3e by %.3e\n",
                 k + 1, dual_res, miss);
}

void SdpTrace::Stage(int stage, int iterations, double obj, double mu, double delta, double gap, double dual_res,
                     double cond_h, double x_max, double lambda_min_z) const {
  if (!on_) return;
  std::fprintf(stderr,
               "stage %d its %d obj %.9g mu %.3e delta %.3e gap %.3e res %.3e cond(H) %.3e |x| %.3e lminZ %.3e\n",
               stage, iterations, obj, mu, delta, gap, dual_res, cond_h, x_max, lambda_min_z);
}

void SdpTrace::StageNotCentered(int stage, int iterations, double obj, double mu, double delta) const {
  if (!on_) return;
  std::fprintf(stderr, "stage %d its %d obj %.9g mu %.3e not centered (Newton decrement %.3g)\n", stage, iterations,
               obj, mu, delta);
}

}  // namespace hinfdob::lmi::internal
