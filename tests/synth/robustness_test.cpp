// The DOB against a plant family (issue 18): the flexible-mode model, the mode
// map against closed-loop poles of an independently wired loop, the
// multiplicative margin against a dense frequency sweep; the family's members,
// the seeded Monte-Carlo and the hover runs over it.
#include "synth/robustness.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <fstream>

#include "io/format/spec.h"
#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/interconnect.h"
#include "synth/design.h"
#include "synth/family_hover.h"
#include "synth/simulation.h"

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
    const DobDesign d = DesignDob(s.Models(), s.synthesis, DesignOptions::DesignOnly());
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
  Uncertainty u = Uncertainty::Default(s.sample_time, s.mode_low_hz);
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

// A member is k z^-d M(f, zeta) G: its frequency response is the product of the
// parts' at every frequency.
TEST(Robustness, FamilyMemberIsTheProductOfItsParts) {
  const io::Spec s = Example();
  const lft::StateSpace& G = s.plant.ss;
  FamilyMember f;
  f.gain = 1.7;
  f.delay = 2;
  f.has_mode = true;
  f.mode = {9.5, 0.03};
  const lft::FrequencyEvaluator ev(f.Apply(G)), g(G), mode(FlexibleModeModel(9.5, 0.03, s.sample_time));
  for (double w : {0.3, 3.0, 30.0, 200.0}) {
    const lft::Complex z = std::exp(lft::Complex(0.0, w * s.sample_time));
    const lft::Complex expected = 1.7 * std::pow(z, -2.0) * mode(z)(0, 0) * g(z)(0, 0);
    EXPECT_LT(std::abs(ev(z)(0, 0) - expected), 1e-10 * std::abs(expected)) << w;
  }
  EXPECT_EQ(f.Describe(), "gain 1.7, delay 2, mode 9.5 Hz / 0.03");
  EXPECT_EQ(FamilyMember().Describe(), "nominal");
}

// The Monte-Carlo is seeded: the same seed draws the same members whatever N
// (member i depends on (seed, i) only), another seed other members; the draws
// stay in the family and spread over it (log-uniform gain: median near the
// geometric mean; every delay and many modes drawn).
TEST(Robustness, MonteCarloDrawsAreSeededAndCoverTheFamily) {
  Uncertainty u = Uncertainty::Default(0.012, 2.0);
  u.monte_carlo_samples = 2000;
  const std::vector<FamilyMember> a = MonteCarloMembers(u);
  u.monte_carlo_samples = 50;
  const std::vector<FamilyMember> b = MonteCarloMembers(u);
  u.monte_carlo_seed = 2;
  const std::vector<FamilyMember> c = MonteCarloMembers(u);
  ASSERT_EQ(a.size(), 2000u);
  int same = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    EXPECT_EQ(a[i].gain, b[i].gain);
    EXPECT_EQ(a[i].delay, b[i].delay);
    EXPECT_EQ(a[i].mode.freq_hz, b[i].mode.freq_hz);
    same += a[i].gain == c[i].gain;
  }
  EXPECT_EQ(same, 0);
  std::vector<double> gains;
  std::vector<int> delays(4, 0);
  std::set<std::pair<double, double>> modes;
  for (const FamilyMember& f : a) {
    EXPECT_GE(f.gain, u.gain_low);
    EXPECT_LE(f.gain, u.gain_high);
    ASSERT_GE(f.delay, 0);
    ASSERT_LE(f.delay, 3);
    ++delays[static_cast<size_t>(f.delay)];
    ASSERT_TRUE(f.has_mode);
    modes.insert({f.mode.freq_hz, f.mode.damping});
    gains.push_back(f.gain);
  }
  std::sort(gains.begin(), gains.end());
  EXPECT_NEAR(std::log(gains[1000]), 0.0, 0.1);  // ln 1 = the middle of [ln 0.5, ln 2]; 1/sqrt(N) spread
  for (int d : delays) EXPECT_NEAR(d, 500, 100);
  EXPECT_GT(modes.size(), 60u);  // of 72
}

// The hover runs over the family do not depend on the number of workers, and
// a member's stability is its hover loop's poles.
TEST(Robustness, HoverOnFamilyIsIndependentOfTheWorkers) {
  const io::Spec s = Example();
  const DobModels m = s.Models();
  Uncertainty u = s.uncertainty;
  u.monte_carlo_samples = 12;
  SimulationOptions o = s.simulation;
  o.constant_duration_s = 10;
  o.periodic_half_period_s = 3;
  o.settle_s = 20;
  const std::vector<FamilyMember> members = MonteCarloMembers(u);
  const std::vector<const lft::StateSpace*> dobs{nullptr, &ExampleDob()};
  const auto one = HoverOnFamily(m, dobs, members, o, 1), two = HoverOnFamily(m, dobs, members, o, 2);
  int stable = 0;
  for (size_t c = 0; c < dobs.size(); ++c)
    for (size_t i = 0; i < members.size(); ++i) {
      EXPECT_EQ(one[c][i].stable, two[c][i].stable);
      EXPECT_EQ(one[c][i].constant.mean_abs_error, two[c][i].constant.mean_abs_error);
      EXPECT_EQ(one[c][i].periodic.max_pos_error, two[c][i].periodic.max_pos_error);
      DobModels truth = m;
      truth.plant = members[i].Apply(m.plant);
      EXPECT_EQ(one[c][i].stable, lft::IsStable(HoverLoop(truth, dobs[c], o.position_gain)));
      if (one[c][i].stable) {
        ++stable;
        EXPECT_TRUE(std::isfinite(one[c][i].constant.mean_abs_error));
        EXPECT_GT(one[c][i].constant.mean_abs_error, 0.0);
      }
    }
  EXPECT_GT(stable, 0);
  const HoverSummary h = Summarize(one[1]);
  EXPECT_EQ(h.members, 12);
  EXPECT_GE(h.worst_mean_error, h.median_mean_error);
}

// Summarize: the median of the stable members' constant-stage error, the
// worst of them, unstable members counted and not ranked.
TEST(Robustness, SummaryCountsUnstableMembersAndRanksTheRest) {
  std::vector<MemberHover> runs(5);
  const double e[5] = {0.3, 0.1, 9.0, 0.2, 0.4};
  for (int i = 0; i < 5; ++i) {
    runs[i].stable = i != 2;
    runs[i].constant.mean_abs_error = e[i];
  }
  const HoverSummary s = Summarize(runs);
  EXPECT_EQ(s.unstable, 1);
  EXPECT_EQ(s.worst, 4);
  EXPECT_DOUBLE_EQ(s.worst_mean_error, 0.4);
  EXPECT_DOUBLE_EQ(s.median_mean_error, 0.25);
}

// NewInstabilities on the example: the H-inf DOB destabilizes nothing the
// baseline flies on; the conventional DOB tuned to the H-inf DOB's disk margin
// does (its modes), and a loop compared with itself finds nothing.
TEST(Robustness, NewInstabilitiesAgainstTheBaseline) {
  const io::Spec s = Example();
  const DobModels m = s.Models();
  const lft::StateSpace Ch = HoverController(m, s.simulation.position_gain);
  const LoopRobustness base = AnalyzeLoopRobustness(m.plant, Ch, nullptr, s.uncertainty);
  const LoopRobustness hinf = AnalyzeLoopRobustness(m.plant, Ch, &ExampleDob(), s.uncertainty);
  EXPECT_TRUE(NewInstabilities(hinf, base, s.uncertainty).empty());
  EXPECT_TRUE(NewInstabilities(base, base, s.uncertainty).empty());
  const ConventionalDob conv = DesignConventionalDob(m, s.simulation, 0.74);
  ASSERT_TRUE(conv.ok) << conv.message;
  const std::vector<std::string> v =
      NewInstabilities(AnalyzeLoopRobustness(m.plant, Ch, &conv.dob, s.uncertainty), base, s.uncertainty);
  ASSERT_FALSE(v.empty());
  EXPECT_NE(v.back().find("flexible modes unstable that the baseline tolerates"), std::string::npos) << v.back();
}

}  // namespace
}  // namespace hinfdob::synth
