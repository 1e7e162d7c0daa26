// The solver's verbose output (options.verbose): one printer for every phase,
// one line per primal-dual iteration or barrier stage on stderr, as Clarabel's
// info_print keeps it in one place.
#pragma once

#include <string>

namespace hinfdob::lmi::internal {

class SdpTrace {
 public:
  explicit SdpTrace(bool on) : on_(on) {}
  bool on() const { return on_; }
  void PrimalDualIteration(int k, double obj, double dual, double mu, double primal_res, double dual_res,
                           double best_merit) const;
  void PrimalDualStep(double sigma, double alpha_p, double alpha_d, double alpha_p_pred, double alpha_d_pred) const;
  void PrimalDualStopped(const std::string& why) const;
  /// The switch to (or refusal of) the least-squares Newton system: how far
  /// the normal equations' dual step missed its equation, and why not if not.
  void PrimalDualLeastSquares(int k, double miss, double dual_res, const char* refused) const;
  void Stage(int stage, int iterations, double obj, double mu, double delta, double gap, double dual_res,
             double cond_h, double x_max, double lambda_min_z) const;
  void StageNotCentered(int stage, int iterations, double obj, double mu, double delta) const;

 private:
  bool on_;
};

}  // namespace hinfdob::lmi::internal
