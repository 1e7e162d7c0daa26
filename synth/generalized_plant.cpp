#include "synth/generalized_plant.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "lft/analysis.h"
#include "lft/interconnect.h"
#include "lft/transfer_function.h"

namespace hinfdob::synth {

namespace {
using Eigen::MatrixXd;
using lft::StateSpace;

void RequireSiso(const StateSpace& s, const char* what) {
  if (s.inputs() != 1 || s.outputs() != 1)
    throw std::invalid_argument(std::string(what) + " must be SISO");
}

int Rank(const MatrixXd& m) {
  if (m.size() == 0) return 0;
  Eigen::JacobiSVD<MatrixXd> svd(m);
  const double tol = kRankRelTol * std::max(1.0, svd.singularValues()(0));
  int r = 0;
  for (Eigen::Index i = 0; i < svd.singularValues().size(); ++i)
    if (svd.singularValues()(i) > tol) ++r;
  return r;
}
}  // namespace

std::string FormatRoot(const lft::Complex& r) {
  char buf[64];
  if (r.imag() == 0.0)
    std::snprintf(buf, sizeof buf, "%.6g", r.real());
  else
    std::snprintf(buf, sizeof buf, "%.6g%+.6gi", r.real(), r.imag());
  return buf;
}

StateSpace Canonical(const StateSpace& s) { return lft::ZpkToSs(lft::SsToZpk(s)); }

GeneralizedPlant BuildFromCanonical(const DobModels& m);

StateSpace BaselineLoop(const DobModels& m) {
  return lft::Feedback(m.plant, m.baseline, -1);
}

GeneralizedPlant BuildGeneralizedPlant(const DobModels& m) {
  RequireSiso(m.plant, "plant");
  RequireSiso(m.baseline, "baseline");
  RequireSiso(m.noise_weight, "noise weight");
  RequireSiso(m.disturbance_weight, "disturbance weight");
  // Canonical realizations: every model goes through its zeros, poles and gain
  // and back to the cascade-of-sections form, so P (and with it the LMI and the
  // solver's path) depends on the transfer functions only, not on the basis the
  // user wrote an ss model in (docs/design/problem.md: generic solvers' answers change with the basis).
  const DobModels c{Canonical(m.plant), Canonical(m.baseline), Canonical(m.noise_weight),
                    Canonical(m.disturbance_weight)};
  return BuildFromCanonical(c);
}

GeneralizedPlant BuildFromCanonical(const DobModels& m) {
  GeneralizedPlant gp;
  gp.expected_order = static_cast<int>(m.plant.order() + m.baseline.order() + m.noise_weight.order() +
                                       m.disturbance_weight.order());
  // S: inputs v = [n', d', g_in, c_in], outputs y = [n, d, y_G, u].
  const StateSpace S =
      lft::Append(lft::Append(m.noise_weight, m.disturbance_weight), lft::Append(m.plant, m.baseline));
  // w = [n', d', d_hat]; g_in = u - d_hat + d; c_in = -(y_G + n).
  MatrixXd Hy = MatrixXd::Zero(4, 4), Hw = MatrixXd::Zero(4, 3);
  Hw(0, 0) = 1.0;
  Hw(1, 1) = 1.0;
  Hy(2, 3) = 1.0;
  Hy(2, 1) = 1.0;
  Hw(2, 2) = -1.0;
  Hy(3, 2) = -1.0;
  Hy(3, 0) = -1.0;
  // [z, u_e, y_m] = [d - d_hat, u - d_hat, y_G + n].
  MatrixXd Ky = MatrixXd::Zero(3, 4), Kw = MatrixXd::Zero(3, 3);
  Ky(0, 1) = 1.0;
  Kw(0, 2) = -1.0;
  Ky(1, 3) = 1.0;
  Kw(1, 2) = -1.0;
  Ky(2, 2) = 1.0;
  Ky(2, 0) = 1.0;
  const StateSpace P = lft::Connect(S, Hy, Hw, Ky, Kw);
  gp.P = lft::Balance(lft::MinimalRealization(P));
  gp.baseline_loop = BaselineLoop(m);
  {
    // Estimation problem: Se inputs [n', d', g_in], outputs [n, d, y_G];
    // external [n', d', d_hat, u_e]; g_in = u_e + d; [z, y_m] = [d - d_hat, y_G + n].
    const StateSpace Se = lft::Append(lft::Append(m.noise_weight, m.disturbance_weight), m.plant);
    MatrixXd Hye = MatrixXd::Zero(3, 3), Hwe = MatrixXd::Zero(3, 4);
    Hwe(0, 0) = 1.0;
    Hwe(1, 1) = 1.0;
    Hye(2, 1) = 1.0;
    Hwe(2, GeneralizedPlant::kUeKnown) = 1.0;
    MatrixXd Kye = MatrixXd::Zero(2, 3), Kwe = MatrixXd::Zero(2, 4);
    Kye(0, 1) = 1.0;
    Kwe(0, 2) = -1.0;
    Kye(1, 2) = 1.0;
    Kye(1, 0) = 1.0;
    gp.estimation = lft::Balance(lft::MinimalRealization(lft::Connect(Se, Hye, Hwe, Kye, Kwe)));
  }

  PlantChecks& c = gp.checks;
  c.baseline_spectral_radius = lft::SpectralRadius(gp.baseline_loop);
  c.baseline_stable = c.baseline_spectral_radius < 1.0;
  using Ch = PlantChannels;
  const StateSpace P2u = lft::Select(gp.P, {Ch::kUe, Ch::kYm}, {Ch::kDhat});  // (A, B2, C2)
  c.stabilizable = lft::UncontrollableModes(P2u, 0.0).empty();
  c.detectable = lft::UnobservableModes(P2u, 0.0).empty();
  const MatrixXd& D = gp.P.D;
  const MatrixXd D12 = D.block(Ch::kZ, Ch::kDhat, 1, 1);
  const MatrixXd D21 = D.block(Ch::kUe, Ch::kNoise, 2, 2);
  const MatrixXd D22 = D.block(Ch::kUe, Ch::kDhat, 2, 1);
  c.rank_D12 = Rank(D12);
  c.rank_D21 = Rank(D21);
  c.d21_full_row_rank = c.rank_D21 == Ch::ny;
  c.norm_D22 = D22.norm();

  for (const auto& p : lft::Poles(gp.P)) {
    if (std::abs(p) < 1.0 - kFixedModeMargin) continue;
    FixedMode f{p, lft::ControllabilityMeasure(P2u, p) <= lft::kPbhRelTol,
                lft::ObservabilityMeasure(P2u, p) <= lft::kPbhRelTol};
    if (f.uncontrollable || f.unobservable) c.fixed_modes.push_back(f);
  }

  char buf[256];
  if (gp.P.order() != gp.expected_order) {
    std::snprintf(buf, sizeof buf,
                  "minimal realization has order %d, not %d: the models share cancelling dynamics",
                  static_cast<int>(gp.P.order()), gp.expected_order);
    c.notes.push_back(buf);
  }
  if (!c.d21_full_row_rank)
    c.notes.push_back("D21 has rank " + std::to_string(c.rank_D21) +
                      " < 2: the problem is singular (noise reaches u_e and y_m through one channel); "
                      "Riccati synthesis does not apply to P; synth solves the estimation plant's LMI, "
                      "whose measurement y_m is noisy in every direction");
  if (c.norm_D22 != 0.0)
    c.notes.push_back("D22 != 0 (u_e depends on d_hat directly): the change-of-variables LMI uses a loop shift; "
                      "the observer forms need none");
  for (const auto& f : c.fixed_modes) {
    std::string what = f.uncontrollable && f.unobservable ? "uncontrollable from d_hat and unobservable"
                       : f.uncontrollable                 ? "uncontrollable from d_hat"
                                                          : "unobservable from [u_e, y_m]";
    c.notes.push_back("mode " + FormatRoot(f.pole) + " is " + what +
                      ": it stays in every closed loop (spectral radius >= " +
                      FormatRoot(std::abs(f.pole)) + ")");
  }
  return gp;
}

}  // namespace hinfdob::synth
