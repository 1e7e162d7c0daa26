// Issue 8: synthesis at order 24 (a generated plant with flexible modes): two
// syntheses of ~0.6 s each; the speed itself is measured in make bench, not here.
#include <gtest/gtest.h>

#include "flexible_spec.h"
#include "test_util.h"
#include "io/format/spec.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"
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

}  // namespace
}  // namespace hinfdob::synth
