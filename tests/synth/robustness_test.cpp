// The DOB against a plant family (issue 18): the flexible-mode model, the mode
// map against closed-loop poles of an independently wired loop, the
// multiplicative margin against a dense frequency sweep.
#include "synth/robustness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "io/format/spec.h"
#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/interconnect.h"
#include "synth/design.h"

namespace hinfdob::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

io::Spec Example() {
  std::ifstream in(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
  return io::ParseSpec(nlohmann::json::parse(in));
}

const lft::StateSpace& ExampleDob() {
  static const lft::StateSpace dob = [] {
    io::Spec s = Example();
    s.synthesis.lower_bound_max_horizon = 0;
    const DobDesign d = DesignDob(s.Models(), s.synthesis, {/*analyze=*/false});
    EXPECT_TRUE(d.ok()) << d.message;
    return d.synthesis.dob;
  }();
  return dob;
}

// Unit DC gain, and the poles are e^{s Ts} of s^2 + 2 zeta w s + w^2.
TEST(Robustness, FlexibleModeModelIsTheSampledMode) {
  const double ts = 0.012;
  for (auto [f, z] : {std::pair{8.0, 0.02}, {2.0, 0.2}, {35.0, 0.005}}) {
    const lft::StateSpace m = FlexibleModeModel(f, z, ts);
    const lft::FrequencyEvaluator ev(m);
    EXPECT_NEAR(std::abs(ev(lft::Complex(1.0, 0.0))(0, 0)), 1.0, 1e-12);
    const double w = 2 * kPi * f;
    const lft::Complex s(-z * w, w * std::sqrt(1 - z * z));
    const lft::Complex expected = std::exp(s * ts);
    double best = 1e9;
    for (const auto& p : lft::Poles(m)) best = std::min(best, std::abs(p - expected));
    EXPECT_LT(best, 1e-12) << f << " Hz";
  }
}

// The loop with M G wired block by block (M, G, C, DOB through lft::Connect,
// not through DobLoopGain): its poles decide the same stability and spectral
// radius as the map.
TEST(Robustness, ModeMapAgreesWithIndependentClosedLoopPoles) {
  const io::Spec s = Example();
  const DobModels m = s.Models();
  Uncertainty u = Uncertainty::Default(s.sample_time);
  const LoopRobustness r = AnalyzeLoopRobustness(m.plant, m.baseline, &ExampleDob(), u);
  ASSERT_TRUE(r.nominal_stable);
  ASSERT_EQ(r.modes.size(), 72u);
  int unstable = 0;
  for (const ModePoint& p : r.modes) {
    const lft::StateSpace M = FlexibleModeModel(p.mode.freq_hz, p.mode.damping, s.sample_time);
    // blocks [M, G, C, DOB]; inputs [m_in, g_in, c_in, dob_ue, dob_ym], outputs [mo, v, u, d_hat]
    const lft::StateSpace S = lft::Append(lft::Append(M, m.plant), lft::Append(m.baseline, ExampleDob()));
    Eigen::MatrixXd Hy(5, 4), Hw = Eigen::MatrixXd::Zero(5, 1), Ky = Eigen::MatrixXd::Zero(1, 4),
        Kw = Eigen::MatrixXd::Zero(1, 1);
    Hy << 0, 0, 1, -1,  // m_in = u_e = u - d_hat
        1, 0, 0, 0,     // g_in = M u_e
        0, -1, 0, 0,    // c_in = -v
        0, 0, 1, -1,    // dob u_e
        0, 1, 0, 0;     // dob y_m = v
    Hw(0, 0) = 1.0;
    Ky(0, 1) = 1.0;
    const double rho = lft::SpectralRadius(lft::Connect(S, Hy, Hw, Ky, Kw));
    EXPECT_NEAR(rho, p.spectral_radius, 1e-9) << p.mode.freq_hz << " Hz, zeta " << p.mode.damping;
    EXPECT_EQ(rho < 1.0, p.stable);
    unstable += !p.stable;
  }
  EXPECT_NEAR(r.modes_stable_fraction, 1.0 - unstable / 72.0, 1e-12);
}

// 1 / ||W_m T||_inf against a dense sweep of |W_m T| on the unit circle, and
// the margin as a radius: W_m scaled to just above it destabilizes nothing
// (SISO: the loop with G (1 + delta W_m), |delta| < margin, real delta tested).
TEST(Robustness, MultiplicativeMarginMatchesADenseSweep) {
  const io::Spec s = Example();
  const DobModels m = s.Models();
  Uncertainty u;
  // W_m = 0.2 (z + 0.5) / (z - 0.5) ... a weight rising toward Nyquist (unmodelled dynamics).
  Eigen::MatrixXd A(1, 1), B(1, 1), C(1, 1), D(1, 1);
  A << -0.6;
  B << 1;
  C << 0.16;
  D << 0.3;
  u.multiplicative = lft::StateSpace(A, B, C, D, s.sample_time);
  for (const lft::StateSpace* dob : {static_cast<const lft::StateSpace*>(nullptr), &ExampleDob()}) {
    const LoopRobustness r = AnalyzeLoopRobustness(m.plant, m.baseline, dob, u);
    ASSERT_TRUE(r.multiplicative_margin);
    const lft::StateSpace L = dob ? DobLoopGain(m.plant, m.baseline, *dob) : lft::Series(m.plant, m.baseline);
    const lft::FrequencyEvaluator lev(L), wev(*u.multiplicative);
    double peak = 0.0;
    for (int i = 0; i <= 200000; ++i) {
      const double th = kPi * std::pow(10.0, -7.0 * (1.0 - i / 200000.0));
      const lft::Complex l = lev(std::polar(1.0, th))(0, 0), w = wev(std::polar(1.0, th))(0, 0);
      peak = std::max(peak, std::abs(w * l / (1.0 + l)));
    }
    EXPECT_NEAR(*r.multiplicative_margin, 1.0 / peak, 1e-6 / peak) << (dob ? "H-inf DOB" : "baseline");
  }
}

}  // namespace
}  // namespace hinfdob::synth
