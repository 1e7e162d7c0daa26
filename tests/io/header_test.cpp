// The generated header: compiles as strict C99 and C++17, matches the double
// precision DOB on 1e5 random samples, self-test vectors hold, SOS tables match.
#include "io/c_header.h"

#include <cctype>

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "lft/freq_response.h"
#include "synth/hinf_synthesis.h"

namespace hinfdob::io {
namespace {

struct Generated {
  Spec spec;
  lft::StateSpace dob, modal;
  std::string header_path;
};

const Generated& Example() {
  static Generated g = [] {
    Generated x;
    x.spec = ParseSpecFile(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
    const auto gp = synth::BuildGeneralizedPlant(x.spec.Models());
    const auto r = synth::SynthesizeDob(gp, x.spec.synthesis);
    EXPECT_TRUE(r.ok) << r.message;
    x.dob = r.dob;
    std::vector<int> integ;
    x.modal = ModalForm(r.dob, &integ);
    const auto f32 = CheckFloat32(gp, x.modal, r.gamma);
    EXPECT_TRUE(f32.stable);
    EXPECT_LE(f32.gamma_rel_change, 0.01);
    const auto parts = synth::SplitDob(r.dob);
    // per process: ctest runs these tests in parallel processes
    const std::string dir = ::testing::TempDir() + "/hdr_" + std::to_string(::getpid());
    std::filesystem::create_directories(dir);
    x.header_path = dir + "/" + x.spec.name + "_dob.h";
    std::ofstream(x.header_path) << GenerateHeader(x.spec, x.modal, integ, parts, r.gamma, f32);
    return x;
  }();
  return g;
}

// Deterministic input sequence shared by the C program and the double reference.
double Lcg(uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return (s >> 8) * (1.0 / 16777216.0) - 0.5;
}

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

int Shell(const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); }

TEST(Header, CompilesStrictlyAsC99AndCpp17) {
  const auto& g = Example();
  const std::string dir = std::filesystem::path(g.header_path).parent_path();
  const std::string src = dir + "/inc.c";
  std::ofstream(src) << "#include \"" << g.header_path << "\"\nint main(void) { " << g.spec.name
                     << "_dob_state s; " << g.spec.name << "_dob_reset(&s); return (int)" << g.spec.name
                     << "_dob_step(&s, 0.0f, 0.0f); }\n";
  EXPECT_EQ(Shell("cc -std=c99 -Wall -Wextra -Werror -pedantic -o " + dir + "/inc_c " + src), 0);
  EXPECT_EQ(Shell("c++ -std=c++17 -Wall -Wextra -Werror -pedantic -x c++ -o " + dir + "/inc_cpp " + src), 0);
}

TEST(Header, Float32StepMatchesDoublePrecisionDob) {
  const auto& g = Example();
  const std::string dir = std::filesystem::path(g.header_path).parent_path();
  const std::string src = dir + "/run.c", exe = dir + "/run", out = dir + "/run.txt";
  const std::string n = g.spec.name;
  std::ofstream(src) << "#include <stdio.h>\n#include <stdint.h>\n#include \"" << g.header_path << "\"\n"
                     << "static double lcg(uint32_t *s) { *s = *s * 1664525u + 1013904223u; return (*s >> 8) * (1.0 / 16777216.0) - 0.5; }\n"
                     << "int main(void) {\n  " << n << "_dob_state s; uint32_t r = 12345u; long k; int bad = 0;\n"
                     << "  " << n << "_dob_reset(&s);\n"
                     << "  for (k = 0; k < " << g.spec.export_options.self_test_samples << "; ++k) {\n"
                     << "    float d = " << n << "_dob_step(&s, " << n << "_dob_self_test_u[k], " << n << "_dob_self_test_y_m[k]);\n"
                     << "    float e = d - " << n << "_dob_self_test_d_hat[k]; if (e < 0) e = -e; if (e > 1e-4f) bad = 1;\n  }\n"
                     << "  printf(\"%d\\n\", bad);\n  " << n << "_dob_reset(&s);\n"
                     << "  for (k = 0; k < 100000; ++k) { float u = (float)lcg(&r), y = (float)lcg(&r);\n"
                     << "    printf(\"%.9g\\n\", (double)" << n << "_dob_step(&s, u, y)); }\n  return 0;\n}\n";
  ASSERT_EQ(Shell("cc -std=c99 -O2 -Wall -Wextra -Werror -pedantic -o " + exe + " " + src), 0);
  ASSERT_EQ(std::system((exe + " > " + out).c_str()), 0);
  std::ifstream in(out);
  int bad = 1;
  in >> bad;
  EXPECT_EQ(bad, 0) << "self-test vectors do not hold";
  // Double-precision reference: result's DOB (not the modal form), same inputs (rounded to float as in C).
  const lft::StateSpace& K = g.dob;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(K.order());
  uint32_t r = 12345u;
  double peak = 0.0, err = 0.0, err_last = 0.0;
  const double d1 = K.D(0, 0), d2 = K.D(0, 1);
  for (int k = 0; k < 100000; ++k) {
    const double u = static_cast<float>(Lcg(r)), y = static_cast<float>(Lcg(r));
    const double dh = ((K.C * x)(0) + d1 * u + d2 * y) / (1.0 + d1);
    x = K.A * x + K.B * Eigen::Vector2d(u - dh, y);
    double f = 0;
    in >> f;
    peak = std::max(peak, std::abs(dh));
    err = std::max(err, std::abs(f - dh));
    if (k >= 90000) err_last = std::max(err_last, std::abs(f - dh));
  }
  EXPECT_LE(err, 1e-4 * peak) << "max error " << err << " peak " << peak;
  EXPECT_LE(err_last, 1e-4 * peak) << "drift at the end";
}

TEST(Header, DoubleVariantCompilesBesideTheFloatOne) {
  const auto& g = Example();
  const std::string dir = std::filesystem::path(g.header_path).parent_path();
  const auto gp = synth::BuildGeneralizedPlant(g.spec.Models());
  const auto parts = synth::SplitDob(g.dob);
  std::vector<int> integ;
  const auto modal = ModalForm(g.dob, &integ);
  const std::string h64 = dir + "/" + g.spec.name + "_dob_f64.h";
  std::ofstream(h64) << GenerateHeader(g.spec, modal, integ, parts, 1.0, CheckFloat32(gp, modal, 1.0), true);
  const std::string n = g.spec.name, src = dir + "/both.c";
  std::ofstream(src) << "#include \"" << g.header_path << "\"\n#include \"" << h64 << "\"\n"
                     << "int main(void) { " << n << "_dob_f64_state s; int k, bad = 0; " << n << "_dob_f64_reset(&s);\n"
                     << "  for (k = 0; k < " << Upper(n) << "_DOB_F64_SELF_TEST_N; ++k) { double d = " << n << "_dob_f64_step(&s, "
                     << n << "_dob_f64_self_test_u[k], " << n << "_dob_f64_self_test_y_m[k]) - " << n
                     << "_dob_f64_self_test_d_hat[k]; if (d > 1e-12 || d < -1e-12) bad = 1; }\n  return bad; }\n";
  ASSERT_EQ(Shell("cc -std=c99 -Wall -Wextra -Werror -pedantic -o " + dir + "/both " + src), 0);
  EXPECT_EQ(std::system((dir + "/both").c_str()), 0) << "double self test";
}

TEST(Header, SosTablesRunInFloatLikeD1AndD2) {
  // The CMSIS tables, run as a float DF1 cascade in C on 1e5 random samples,
  // against the double-precision simulation of D1 and D2.
  const auto& g = Example();
  const std::string dir = std::filesystem::path(g.header_path).parent_path();
  const std::string n = g.spec.name, src = dir + "/sos.c", exe = dir + "/sos", out = dir + "/sos.txt";
  std::ofstream(src) << "#include <stdio.h>\n#include <stdint.h>\n#include \"" << g.header_path << "\"\n"
                     << "static double lcg(uint32_t *s) { *s = *s * 1664525u + 1013904223u; return (*s >> 8) * (1.0 / 16777216.0) - 0.5; }\n"
                     << "static float run(const float (*c)[5], int ns, float w[][4], float x) {\n"
                     << "  int k; for (k = 0; k < ns; ++k) { float y = c[k][0]*x + c[k][1]*w[k][0] + c[k][2]*w[k][1] + c[k][3]*w[k][2] + c[k][4]*w[k][3];\n"
                     << "    w[k][1] = w[k][0]; w[k][0] = x; w[k][3] = w[k][2]; w[k][2] = y; x = y; } return x; }\n"
                     << "int main(void) { float w1[16][4] = {{0}}, w2[16][4] = {{0}}; uint32_t r = 777u; long k;\n"
                     << "  for (k = 0; k < 100000; ++k) { float u = (float)lcg(&r), y = (float)lcg(&r);\n"
                     << "    printf(\"%.9g %.9g\\n\", (double)run(" << n << "_dob_D1_sos, " << Upper(n) << "_DOB_D1_SECTIONS, w1, u), (double)run("
                     << n << "_dob_D2_sos, " << Upper(n) << "_DOB_D2_SECTIONS, w2, y)); }\n  return 0; }\n";
  ASSERT_EQ(Shell("cc -std=c99 -O2 -Wall -Wextra -Werror -pedantic -o " + exe + " " + src), 0);
  ASSERT_EQ(std::system((exe + " > " + out).c_str()), 0);
  const auto parts = synth::SplitDob(g.dob);
  std::ifstream in(out);
  uint32_t r = 777u;
  const lft::StateSpace &a = parts.D1.ss, &b = parts.D2.ss;
  Eigen::VectorXd xa = Eigen::VectorXd::Zero(a.order()), xb = Eigen::VectorXd::Zero(b.order());
  double pa = 0, pb = 0, ea = 0, eb = 0;
  for (int k = 0; k < 100000; ++k) {
    const double u = static_cast<float>(Lcg(r)), y = static_cast<float>(Lcg(r));
    const double ya = (a.C * xa)(0) + a.D(0, 0) * u, yb = (b.C * xb)(0) + b.D(0, 0) * y;
    xa = (a.A * xa + a.B * u).eval();
    xb = (b.A * xb + b.B * y).eval();
    double fa = 0, fb = 0;
    in >> fa >> fb;
    pa = std::max(pa, std::abs(ya));
    pb = std::max(pb, std::abs(yb));
    ea = std::max(ea, std::abs(fa - ya));
    eb = std::max(eb, std::abs(fb - yb));
  }
  EXPECT_LE(ea, 1e-4 * pa) << "D1 sos";
  EXPECT_LE(eb, 1e-4 * pb) << "D2 sos";
}

TEST(Header, SosTablesMatchTheirModels) {
  const auto& g = Example();
  const auto parts = synth::SplitDob(g.dob);
  for (const auto* part : {&parts.D1, &parts.D2, &parts.Q}) {
    const auto sos = ZpkToSos(part->zpk);
    const lft::FrequencyEvaluator ev(part->ss);
    for (double th : {0.001, 0.1, 1.0, 3.0}) {
      const lft::Complex zi = std::polar(1.0, -th);  // z^-1
      lft::Complex h = 1.0;
      for (const auto& s : sos) h *= (s[0] + s[1] * zi + s[2] * zi * zi) / (1.0 + s[3] * zi + s[4] * zi * zi);
      const lft::Complex ref = ev(std::polar(1.0, th))(0, 0);
      EXPECT_LE(std::abs(h - ref), 1e-8 * (1 + std::abs(ref))) << th;
    }
    // poles nearest the unit circle in the last section (scipy's order)
    if (sos.size() >= 2) {
      auto rad = [](const std::array<double, 5>& s) { return std::sqrt(std::abs(s[4])); };
      EXPECT_GE(rad(sos.back()) + 1e-12, rad(sos.front()));
    }
  }
}

// Closed forms: a strictly proper part gets its missing zeros at infinity (a
// delay in the z^-1 form), not at the origin (which would be an advance).
TEST(Header, SosOfStrictlyProperPartsClosedForm) {
  lft::Zpk h;
  h.poles = {0.5, 0.2};
  h.gain = 2.0;
  auto sos = ZpkToSos(h);  // 2 / ((z - 0.5)(z - 0.2)) = 2 z^-2 / (1 - 0.7 z^-1 + 0.1 z^-2)
  ASSERT_EQ(sos.size(), 1u);
  const std::array<double, 5> want0 = {0.0, 0.0, 2.0, -0.7, 0.1};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(sos[0][i], want0[i], 1e-15) << i;
  h.zeros = {-0.3};
  sos = ZpkToSos(h);  // 2 (z + 0.3) / (...) = (2 z^-1 + 0.6 z^-2) / (...)
  ASSERT_EQ(sos.size(), 1u);
  const std::array<double, 5> want1 = {0.0, 2.0, 0.6, -0.7, 0.1};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(sos[0][i], want1[i], 1e-15) << i;
  // three poles, one zero: the section with the zero keeps it, the other has none
  h.poles = {0.9, 0.5, 0.2};
  sos = ZpkToSos(h);
  ASSERT_EQ(sos.size(), 2u);
  for (double th : {0.01, 0.7, 2.5}) {
    const lft::Complex z = std::polar(1.0, th), zi = 1.0 / z;
    const lft::Complex ref = 2.0 * (z + 0.3) / ((z - 0.9) * (z - 0.5) * (z - 0.2));
    lft::Complex got = 1.0;
    for (const auto& q : sos) got *= (q[0] + q[1] * zi + q[2] * zi * zi) / (1.0 + q[3] * zi + q[4] * zi * zi);
    EXPECT_LE(std::abs(got - ref), 1e-12 * std::abs(ref)) << th;
  }
}

TEST(Header, ByteIdenticalForTheSameSpec) {
  const auto& g = Example();
  std::ifstream a(g.header_path);
  const std::string first((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  EXPECT_EQ(first.find("timestamp"), std::string::npos);
  EXPECT_NE(first.find(g.spec.sha256), std::string::npos);
  const auto gp = synth::BuildGeneralizedPlant(g.spec.Models());
  const auto r = synth::SynthesizeDob(gp, g.spec.synthesis);
  std::vector<int> integ;
  const auto modal = ModalForm(r.dob, &integ);
  const std::string second =
      GenerateHeader(g.spec, modal, integ, synth::SplitDob(r.dob), r.gamma, CheckFloat32(gp, modal, r.gamma));
  EXPECT_EQ(first, second);
}

}  // namespace
}  // namespace hinfdob::io
