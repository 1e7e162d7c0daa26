#include "synth/generalized_plant.h"

#include <gtest/gtest.h>

#include "io/format/spec.h"
#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "test_util.h"

namespace hinfdob::synth {
namespace {

using lft::Complex;
// P is built by exact algebra plus orthogonal minimal-realization and power-of-2
// balancing: agreement with the scalar formulas is rounding-level, relative.
constexpr double kPlantRelTol = 1e-9;

io::Spec ExampleSpec() {
  return io::ParseSpecFile(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
}

TEST(GeneralizedPlant, ExampleOrderPolesAndChecks) {
  const io::Spec spec = ExampleSpec();
  const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
  EXPECT_EQ(gp.P.order(), 9);
  EXPECT_EQ(gp.expected_order, 9);
  EXPECT_NEAR(lft::SpectralRadius(gp.P), 0.9996, 1e-12);  // the Wd pole
  EXPECT_TRUE(gp.checks.baseline_stable);
  EXPECT_LT(gp.checks.baseline_spectral_radius, 0.9996);
  EXPECT_TRUE(gp.checks.stabilizable);
  EXPECT_TRUE(gp.checks.detectable);
  EXPECT_EQ(gp.checks.rank_D12, 1);
  EXPECT_EQ(gp.checks.rank_D21, 1);  // singular problem (docs/design/problem.md)
  EXPECT_FALSE(gp.checks.d21_full_row_rank);
  EXPECT_NEAR(gp.checks.norm_D22, 1.0, 1e-15);
  ASSERT_EQ(gp.checks.fixed_modes.size(), 1u);
  EXPECT_NEAR(gp.checks.fixed_modes[0].pole.real(), 0.9996, 1e-12);
  EXPECT_TRUE(gp.checks.fixed_modes[0].uncontrollable);
}

TEST(GeneralizedPlant, MatchesScalarFormulasAtManyFrequencies) {
  const io::Spec spec = ExampleSpec();
  const DobModels m = spec.Models();
  const GeneralizedPlant gp = BuildGeneralizedPlant(m);
  const lft::FrequencyEvaluator P(gp.P);
  for (double th : lft::LogGrid(1e-4, 3.1, 200)) {
    const Complex z = std::polar(1.0, th);
    const Complex G = testing::DirectEval(m.plant, z)(0, 0), C = testing::DirectEval(m.baseline, z)(0, 0);
    const Complex Wn = testing::DirectEval(m.noise_weight, z)(0, 0);
    const Complex Wd = testing::DirectEval(m.disturbance_weight, z)(0, 0);
    const Complex S = 1.0 / (1.0 + G * C);
    // y_m = S (G d + n - G d_hat), u_e = -C y_m - d_hat, z = d - d_hat
    Eigen::MatrixXcd ref(3, 3);
    ref << 0.0, Wd, -1.0,                        // z
        -C * S * Wn, -C * S * G * Wd, C * S * G - 1.0,  // u_e
        S * Wn, S * G * Wd, -S * G;                 // y_m
    const Eigen::MatrixXcd got = P(z);
    EXPECT_LE((got - ref).norm(), kPlantRelTol * ref.norm()) << "theta " << th;
  }
}

TEST(GeneralizedPlant, DetectsNonMinimalModels) {
  // A PID zero that cancels a plant pole: the minimal plant has order 8 and a note says why.
  io::Spec spec = ExampleSpec();
  DobModels m = spec.Models();
  Eigen::MatrixXd A(1, 1), B(1, 1), C(1, 1), D(1, 1);
  // C(z) = 0.05 (z - 0.929)/(z - 1): cancels G's pole at 0.929
  A << 1.0;
  B << 1.0;
  C << 0.05 * (1.0 - 0.929);
  D << 0.05;
  m.baseline = lft::StateSpace(A, B, C, D, 0.012);
  const GeneralizedPlant gp = BuildGeneralizedPlant(m);
  EXPECT_EQ(gp.expected_order, 8);
  EXPECT_EQ(gp.P.order(), 8);
}

}  // namespace
}  // namespace hinfdob::synth
