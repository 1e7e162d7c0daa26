#include "synth/dob_analysis.h"

#include <gtest/gtest.h>

#include <fstream>

#include "io/format/spec.h"
#include "lft/freq_response.h"
#include "lft/interconnect.h"
#include "lft/analysis.h"
#include "synth/hinf_synthesis.h"
#include "test_util.h"

namespace hinfdob::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

io::Spec Example() { return io::ParseSpecFile(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json"); }

// Reference values of issue 6, computed independently for the example's baseline
// loop C G; quoted to 4 digits, so compared to the last quoted digit.
TEST(DobAnalysis, BaselineMarginsOfTheExample) {
  const io::Spec spec = Example();
  const DobModels m = spec.Models();
  const lft::LoopMargins b = lft::Margins(lft::Series(m.plant, m.baseline));
  ASSERT_TRUE(b.closed_loop_stable);
  ASSERT_GE(b.gain_crossovers.size(), 1u);
  EXPECT_NEAR(b.phase_margin_w, 1.888, 0.0005);
  EXPECT_NEAR(b.phase_margin_deg, 76.68, 0.005);
  EXPECT_NEAR(b.gain_margin_w, 62.38, 0.005);
  EXPECT_NEAR(b.gain_margin_db, 30.77, 0.005);
  EXPECT_NEAR(b.disk.alpha, 1.578, 0.0005);
  EXPECT_NEAR(b.disk.gain_margin_db, 18.57, 0.005);
  EXPECT_NEAR(b.disk.phase_margin_deg, 76.55, 0.005);
}

// The closed-loop channels against the scalar loop solved at each frequency
// (independent of lft's interconnections), and the figures of the paper.
TEST(DobAnalysis, ExampleChannelsAndBandwidth) {
  const io::Spec spec = Example();
  const DobModels m = spec.Models();
  const SynthesisResult r = SynthesizeDob(BuildGeneralizedPlant(m), spec.synthesis);
  ASSERT_TRUE(r.ok()) << r.message;
  const DobLoops l = BuildDobLoops(m, r.dob);
  const lft::FrequencyEvaluator ed(l.d_to_dhat), en(l.n_to_dhat), eL(l.L_dob);
  for (double w : {0.01, 0.3, 3.0, 12.0, 60.0, 300.0}) {
    const lft::Complex z = std::polar(1.0, w * m.plant.Ts);
    const lft::Complex G = testing::DirectEval(m.plant, z)(0, 0), C = testing::DirectEval(m.baseline, z)(0, 0);
    const Eigen::MatrixXcd D = testing::DirectEval(r.dob, z);
    const lft::Complex D1 = D(0, 0), D2 = D(0, 1);
    // unknowns [y, u_e, dh]: y = G(u_e + d) + n, u_e = -C y - dh, dh = D1 u_e + D2 y
    Eigen::Matrix3cd M;
    M << 1.0, -G, 0.0, C, 1.0, 1.0, -D2, -D1, 1.0;
    const Eigen::Vector3cd from_d = M.lu().solve(Eigen::Vector3cd(G, 0.0, 0.0));
    const Eigen::Vector3cd from_n = M.lu().solve(Eigen::Vector3cd(1.0, 0.0, 0.0));
    EXPECT_LT(std::abs(ed.AtFrequency(w)(0, 0) - from_d(2)), 1e-8 * (1 + std::abs(from_d(2)))) << w;
    EXPECT_LT(std::abs(en.AtFrequency(w)(0, 0) - from_n(2)), 1e-8 * (1 + std::abs(from_n(2)))) << w;
    const lft::Complex Ldob = (C + D2) * G / (1.0 + D1);
    // The lft path evaluates a loop with poles near z = 1 (|L| = 4e5 at 0.01
    // rad/s): unbalanced it was off by 1.4e-8 relative with the estimator-form
    // DOB, so DobLoopGain balances it; the scalar formula is right to 9e-13
    // (checked in long double).
    EXPECT_LT(std::abs(eL.AtFrequency(w)(0, 0) - Ldob), 1e-8 * (1 + std::abs(Ldob))) << w;
  }
  const EstimationBandwidth b = Bandwidth(l);
  // paper: about 2 Hz for its (unlisted) PID; with the example's PID 1.007 Hz (README), pinned to
  // 1 %, and the -3 dB crossing itself checked against the response below
  EXPECT_NEAR(b.bw_3db_hz, 1.007, 0.01);
  EXPECT_EQ(b.band_low_hz, 0.0);
  EXPECT_LT(b.band_high_hz, b.bw_3db_hz);
  // the band edges are where the response says they are
  const lft::FrequencyEvaluator e(l.d_to_dhat);
  EXPECT_NEAR(20 * std::log10(std::abs(e.AtFrequency(2 * kPi * b.bw_3db_hz)(0, 0))), -3.0, 1e-8);
  EXPECT_NEAR(std::abs(20 * std::log10(std::abs(e.AtFrequency(2 * kPi * b.band_high_hz)(0, 0)))), 1.0, 1e-8);
  const DobAnalysis a = AnalyzeDob(m, r.dob);
  EXPECT_TRUE(a.with_dob.closed_loop_stable);
  EXPECT_GT(a.with_dob.disk.alpha, 0.0);
  // the margins are where the loop gain, evaluated independently (dense LU, scalar formula), says
  auto L = [&](double w) {
    const lft::Complex z = std::polar(1.0, w * m.plant.Ts);
    const lft::Complex G = testing::DirectEval(m.plant, z)(0, 0), C = testing::DirectEval(m.baseline, z)(0, 0);
    const Eigen::MatrixXcd D = testing::DirectEval(r.dob, z);
    return (C + D(0, 1)) * G / (1.0 + D(0, 0));
  };
  const lft::Complex lp = L(a.with_dob.phase_margin_w), lg = L(a.with_dob.gain_margin_w);
  EXPECT_NEAR(std::abs(lp), 1.0, 1e-6);
  EXPECT_NEAR(180.0 + std::arg(lp) * 180.0 / kPi, a.with_dob.phase_margin_deg, 1e-4);
  EXPECT_NEAR(std::abs(std::imag(lg)), 0.0, 1e-6 * std::abs(lg));
  EXPECT_LT(std::real(lg), 0.0);
  EXPECT_NEAR(-20.0 * std::log10(std::abs(lg)), a.with_dob.gain_margin_db, 1e-4);
  EXPECT_NEAR(a.with_dob.delay_margin_s, a.with_dob.phase_margin_deg * kPi / 180.0 / a.with_dob.phase_margin_w, 1e-9);
  std::printf("with DOB: PM %.2f deg at %.4g rad/s, GM %.2f dB at %.4g rad/s, disk alpha %.4f, DM %.4g s; "
              "band 0..%.3f Hz, -3 dB %.3f Hz, n->dhat peak %.2f dB at %.3g Hz\n",
              a.with_dob.phase_margin_deg, a.with_dob.phase_margin_w, a.with_dob.gain_margin_db,
              a.with_dob.gain_margin_w, a.with_dob.disk.alpha, a.with_dob.delay_margin_s, b.band_high_hz,
              b.bw_3db_hz, b.n_peak_db, b.n_peak_hz);
}

// With a light noise weight and a slower Wd the H-inf DOB comes out with an
// unstable pole. The loop with it is stable (synth verified it); the margins
// must see that loop, with one copy of the DOB's states, not a realization in
// which the DOB's unstable modes are duplicated and hidden.
TEST(DobAnalysis, MarginsSeeTheTrueLoopOfAnUnstableDob) {
  std::ifstream in(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
  nlohmann::json doc = nlohmann::json::parse(in);
  for (auto& c : doc["weights"]["noise"]["tf"]["num"]) c = c.get<double>() * 0.25;
  doc["weights"]["disturbance"]["tf"]["den"][1] = -0.9999;
  // The observer form of the full P (the estimator form's DOB is the estimation
  // error's observer, stable by construction).
  doc["synthesis"]["formulation"] = "observer";
  const io::Spec spec = io::ParseSpec(doc);
  const DobModels m = spec.Models();
  const SynthesisResult r = SynthesizeDob(BuildGeneralizedPlant(m), spec.synthesis);
  ASSERT_TRUE(r.ok()) << r.message;
  const double dob_rho = lft::SpectralRadius(r.dob);
  EXPECT_GE(dob_rho, 1.0) << "the case no longer exercises an unstable DOB";
  const DobAnalysis a = AnalyzeDob(m, r.dob);
  EXPECT_TRUE(a.with_dob.closed_loop_stable);
  EXPECT_GT(a.with_dob.disk.alpha, 0.5);
  // the loop 1/(1 + L_dob) has the poles of the verified closed loop (minus the Wd mode)
  EXPECT_LT(a.with_dob.closed_loop_spectral_radius, 1.0);
}

}  // namespace
}  // namespace hinfdob::synth
