// DesignDob: the one pipeline gives what its steps give when called one by one.
#include "synth/design.h"

#include <gtest/gtest.h>

#include <fstream>

#include "io/format/spec.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"

namespace hinfdob::synth {
namespace {

io::Spec Example() { return io::ParseSpecFile(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json"); }

TEST(Design, NotRunUntilCalled) {
  const DobDesign d;
  EXPECT_EQ(d.status, DesignStatus::kNotRun);
  EXPECT_FALSE(d.ok());
  EXPECT_STREQ(ToString(d.status), "not_run");
}

TEST(Design, ExampleMatchesTheStepsOneByOne) {
  const io::Spec spec = Example();
  const DobDesign d = DesignDob(spec.Models(), spec.synthesis);
  ASSERT_TRUE(d.ok()) << d.message;
  EXPECT_STREQ(ToString(d.status), "ok");
  EXPECT_TRUE(d.message.empty());
  // the steps by hand
  const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
  const SynthesisResult r = SynthesizeDob(gp, spec.synthesis);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.status, SynthesisStatus::kVerified);
  EXPECT_EQ(d.synthesis.gamma, r.gamma);  // deterministic: the same numbers, bit for bit
  EXPECT_EQ(d.synthesis.dob.A, r.dob.A);
  EXPECT_NEAR(d.gamma_baseline, lft::HinfNorm(spec.disturbance_weight.ss).value, 1e-9 * d.gamma_baseline);
  const Float32Check f = CheckFloat32(gp, lft::ModalForm(r.dob).ss, r.gamma);
  EXPECT_EQ(d.float32.gamma, f.gamma);
  EXPECT_TRUE(d.float32.Accepted());
  EXPECT_LE(d.float32.gamma_rel_change, kFloat32GammaTol);
  const DobAnalysis a = AnalyzeDob(spec.Models(), r.dob);
  EXPECT_EQ(d.analysis.with_dob.phase_margin_deg, a.with_dob.phase_margin_deg);
  EXPECT_EQ(d.analysis.bandwidth.bw_3db_hz, a.bandwidth.bw_3db_hz);
  EXPECT_EQ(d.parts.D1.zpk.gain, SplitDob(r.dob).D1.zpk.gain);
  EXPECT_TRUE(d.modal.modal);
  EXPECT_EQ(d.modal.ss.order(), r.dob.order());
}

// A synthesis that cannot finish (one Newton iteration allowed) is reported as a
// status with a message, not an exception.
TEST(Design, FailuresAreStatusesWithAMessage) {
  io::Spec spec = Example();
  SynthesisOptions o = spec.synthesis;
  o.max_iterations = 1;  // the SDP cannot finish: no verified DOB
  const DobDesign d = DesignDob(spec.Models(), o);
  EXPECT_EQ(d.status, DesignStatus::kSynthesisFailed) << ToString(d.status);
  EXPECT_NE(d.message.find("synthesis failed"), std::string::npos) << d.message;
  EXPECT_EQ(d.synthesis.status, SynthesisStatus::kGammaSolveFailed) << ToString(d.synthesis.status);
  EXPECT_FALSE(d.synthesis.ok());
  EXPECT_EQ(SynthesisResult().status, SynthesisStatus::kNotRun);
  EXPECT_STREQ(ToString(SynthesisStatus::kVerified), "verified");
}

}  // namespace
}  // namespace hinfdob::synth
