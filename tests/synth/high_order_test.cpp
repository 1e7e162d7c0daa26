// Issue 8: synthesis at order 24 (a generated plant with flexible modes): two
// syntheses of ~0.6 s each; the speed itself is measured in make bench, not here.
#include <gtest/gtest.h>

#include "flexible_spec.h"
#include "test_util.h"
#include "io/format/spec.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"
#include "lmi/sdp_solver.h"
#include "synth/hinf_synthesis.h"

namespace hinfdob::synth {
namespace {

using nlohmann::json;
constexpr double kRealizationSpread = 1e-4;  // as for the example (issue 4)

TEST(HighOrder, Order24IsStableVerifiedAndRealizationIndependent) {
  const json doc = testing::FlexibleSpec(24);
  const io::Spec spec = io::ParseSpec(doc);
  const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
  ASSERT_EQ(gp.P.order(), 24);
  const SynthesisResult r = SynthesizeDob(gp, spec.synthesis);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.closed_loop_stable);
  EXPECT_LE(r.gamma, r.gamma_lmi * (1 + spec.synthesis.verify_tolerance));
  // independent check of the verified norm: the closed loop again, through lft
  const double again = lft::HinfNorm(lft::LftLower(gp.P, r.dob)).value;
  EXPECT_NEAR(again, r.gamma, 1e-6 * r.gamma);
  EXPECT_LE(r.gamma, lft::HinfNorm(spec.disturbance_weight.ss).value);
  // The path's end: gamma_min within 1e-6 of the certified lower bound (the
  // balanced coordinates throughout ended 2.1e-6 above it: 0.9806260 vs 0.9806239).
  ASSERT_TRUE(r.gamma_lower_bound.has_value()) << r.lower_bound.why;
  EXPECT_LE(r.gamma_lower_bound.value(), r.gamma_min_lmi);
  EXPECT_LE(r.gamma_min_lmi, r.gamma_lower_bound.value() * (1 + 1e-6));
  // the same plant as ss in a permuted basis with states scaled 1e-3 .. 1e3
  const lft::StateSpace g = spec.plant.ss;
  const int n = static_cast<int>(g.order());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) T(i, (7 * i + 3) % n) = std::pow(10.0, -3.0 + 6.0 * ((5 * i) % n) / (n - 1));
  const lft::StateSpace gs = lft::SimilarityTransform(g, T);
  json ss = doc;
  ss["plant"] = {{"ss", {{"A", testing::JsonMatrix(gs.A)}, {"B", testing::JsonMatrix(gs.B)}, {"C", testing::JsonMatrix(gs.C)}, {"D", testing::JsonMatrix(gs.D)}}}};
  const io::Spec spec2 = io::ParseSpec(ss);
  const SynthesisResult r2 = SynthesizeDob(BuildGeneralizedPlant(spec2.Models()), spec2.synthesis);
  ASSERT_TRUE(r2.ok()) << r2.message;
  std::printf("order 24: gamma %.7f (factors), %.7f (ss, permuted and scaled); %.1f s + %.1f s\n", r.gamma, r2.gamma,
              r.time_solve_s, r2.time_solve_s);
  EXPECT_NEAR(r2.gamma, r.gamma, kRealizationSpread * r.gamma);
}

// Synthesis refuses a plant whose SDP would not fit before building it: the
// estimate from the dimensions alone matches the solver's estimate of the LMI
// actually built (within 10 %), for each formulation and several orders.
TEST(HighOrder, MemoryEstimateMatchesTheBuiltLmi) {
  for (int order : {9, 14, 24}) {
    const io::Spec spec = io::ParseSpec(testing::FlexibleSpec(order));
    const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
    for (Formulation f : {Formulation::kEstimator, Formulation::kObserver, Formulation::kChangeOfVariables}) {
      SynthesisOptions o = spec.synthesis;
      o.formulation = f;
      const std::optional<double> est = EstimateSynthesisBytes(gp, o);
      if (!est) continue;  // the formulation does not apply
      const double built = lmi::EstimateSolverBytes(GammaSdp(gp, f, nullptr, /*bounded=*/true));
      EXPECT_NEAR(*est, built, 0.1 * built) << "order " << order << ", " << ToString(f);
    }
  }
  // Under a limit below its estimate the order-44 plant is refused, with a message.
  const io::Spec spec = io::ParseSpec(testing::FlexibleSpec(44));
  const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
  SynthesisOptions o = spec.synthesis;
  const double est_mib = *EstimateSynthesisBytes(gp, o) / (1024.0 * 1024.0);
  std::printf("order 44: estimated %.1f MiB\n", est_mib);
  ASSERT_GT(est_mib, 16.0);
  o.memory_limit_mib = 16;
  const SynthesisResult r = SynthesizeDob(gp, o);
  EXPECT_EQ(r.status, SynthesisStatus::kTooLarge);
  EXPECT_NE(r.message.find("above the limit of 16.0 MiB"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace hinfdob::synth
