// The generated header as flight code: compiles as strict C99 and C++17 (and
// for a Cortex-M4F when arm-none-eabi-gcc is there), its step matches the
// double-precision DOB, its SOS tables run in float32 like the parts they came
// from at every order, and in closed loop with the plant and the PID it
// survives bad samples, saturation and engagement.
#include "io/codegen/c_header.h"

#include <cctype>

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "flexible_spec.h"
#include "scratch.h"
#include "shell_util.h"
#include "random_spec.h"
#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/sos.h"
#include "synth/design.h"
#include "synth/header_plan.h"
#include "synth/hinf_synthesis.h"

namespace hinfdob::io {
namespace {

struct Generated {
  Spec spec;
  lft::StateSpace dob;
  synth::DobParts parts;
  HeaderPlan plan;
  synth::Float32Check f32;
  double gamma = 0.0;
  std::string dir, header_path;
};

using testing::Upper;

int Shell(const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); }

Generated Generate(const nlohmann::json& doc, const std::string& tag) {
  Generated x;
  x.spec = ParseSpec(doc);
  const synth::DobDesign d = synth::DesignDob(x.spec.Models(), x.spec.synthesis, synth::DesignOptions::DesignOnly());
  EXPECT_TRUE(d.ok()) << d.message;
  x.dob = d.synthesis.dob;
  x.gamma = d.synthesis.gamma;
  x.parts = d.parts;
  x.plan = PlanHeader(x.spec, d.modal, x.dob, x.parts);
  x.f32 = d.float32;
  x.dir = testing::ScratchRoot() + "/hdr_" + tag;
  std::filesystem::create_directories(x.dir);
  x.header_path = x.dir + "/" + x.spec.name + "_dob.h";
  std::ofstream(x.header_path) << GenerateHeader(x.spec, x.plan, x.gamma, x.f32);
  return x;
}

nlohmann::json ExampleDoc() {
  std::ifstream in(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
  return nlohmann::json::parse(in);
}

const Generated& Example() {
  static Generated g = Generate(ExampleDoc(), "ex");
  return g;
}

// Deterministic input sequence shared by the C programs and the double references.
double Lcg(uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return (s >> 8) * (1.0 / 16777216.0) - 0.5;
}
const char* kLcgC =
    "static double lcg(uint32_t *s) { *s = *s * 1664525u + 1013904223u; return (*s >> 8) * (1.0 / 16777216.0) - 0.5; }\n";

// Compiles `src` with the header's implementation and runs it; stdout as numbers.
std::vector<double> RunC(const Generated& g, const std::string& name, const std::string& body) {
  const std::string src = g.dir + "/" + name + ".c", exe = g.dir + "/" + name, out = g.dir + "/" + name + ".txt";
  std::ofstream(src) << "#include <stdio.h>\n#include <stdint.h>\n#define " << Upper(g.spec.name)
                     << "_DOB_IMPLEMENTATION\n#include \"" << g.header_path << "\"\n"
                     << (body.find("lcg(") != std::string::npos ? kLcgC : "") << body;
  EXPECT_EQ(Shell("cc -std=c99 -O2 -Wall -Wextra -Werror -pedantic -o " + exe + " " + src + " -lm"), 0) << src;
  EXPECT_EQ(std::system((exe + " > " + out).c_str()), 0);
  std::ifstream in(out);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) v.push_back(tok == "nan" || tok == "-nan" ? std::nan("") : std::stod(tok));
  return v;
}

// ---------------------------------------------------------------- compile and match

TEST(Header, CompilesStrictlyAsC99AndCpp17InSeveralFiles) {
  const auto& g = Example();
  const std::string n = g.spec.name, N = Upper(n);
  // two translation units: one holds the implementation, the other only calls
  const std::string a = g.dir + "/impl.c", b = g.dir + "/use.c";
  std::ofstream(a) << "#define " << N << "_DOB_IMPLEMENTATION\n#include \"" << g.header_path << "\"\n"
                   << "float other(float u, float y);\n"
                   << "int main(void) { " << n << "_dob_state s; " << n << "_dob_reset(&s); return (int)(" << n
                   << "_dob_step(&s, 0.0f, 0.0f) + other(0.0f, 0.0f)); }\n";
  std::ofstream(b) << "#include \"" << g.header_path << "\"\n#include \"" << g.header_path << "\"\n"
                   << "float other(float u, float y);\n"
                   << "float other(float u, float y) { static " << n << "_dob_state s; float d = " << n
                   << "_dob_output(&s, u, y); " << n << "_dob_update(&s, u - d, y); return d; }\n";
  const std::string flags =
      " -Wall -Wextra -Werror -pedantic -Wconversion -Wdouble-promotion -Wshadow -Wunused-const-variable ";
  EXPECT_EQ(Shell("cc -std=c99" + flags + "-o " + g.dir + "/two_c " + a + " " + b), 0);
  EXPECT_EQ(Shell("c++ -std=c++17" + flags + "-x c++ -o " + g.dir + "/two_cpp " + a + " " + b), 0);
  // without the implementation anywhere the tables are not defined: a link error, not a silent copy
  const std::string c = g.dir + "/main_only.c";
  std::ofstream(c) << "#include \"" << g.header_path << "\"\nfloat other(float u, float y);\n"
                   << "int main(void) { return (int)other(0.0f, 0.0f); }\n";
  EXPECT_EQ(Shell("cc -std=c99 -c -o " + g.dir + "/use.o " + b), 0);
  EXPECT_NE(Shell("cc -std=c99 -o " + g.dir + "/none " + c + " " + g.dir + "/use.o"), 0);
}

TEST(Header, Float32StepMatchesDoublePrecisionDob) {
  const auto& g = Example();
  const std::string n = g.spec.name;
  const auto v = RunC(g, "run",
                      "int main(void) {\n  " + n + "_dob_state s; uint32_t r = 12345u; long k; int bad = 0;\n  " + n +
                          "_dob_reset(&s);\n  for (k = 0; k < " + Upper(n) + "_DOB_SELF_TEST_N; ++k) {\n    float d = " + n +
                          "_dob_step(&s, " + n + "_dob_self_test_u[k], " + n + "_dob_self_test_y_m[k]);\n    float e = d - " +
                          n + "_dob_self_test_d_hat[k]; if (e < 0) e = -e; if (e > 1e-4f) bad = 1;\n  }\n" +
                          "  printf(\"%d %u\\n\", bad, (unsigned)s.faults);\n  " + n + "_dob_reset(&s);\n" +
                          "  for (k = 0; k < 100000; ++k) { float u = (float)lcg(&r), y = (float)lcg(&r);\n" +
                          "    printf(\"%.9g\\n\", (double)" + n + "_dob_step(&s, u, y)); }\n  return 0;\n}\n");
  ASSERT_EQ(v.size(), 100002u);
  EXPECT_EQ(v[0], 0.0) << "self-test vectors do not hold";
  EXPECT_EQ(v[1], 0.0) << "faults on the self test";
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
    const double f = v[2 + k];
    peak = std::max(peak, std::abs(dh));
    err = std::max(err, std::abs(f - dh));
    if (k >= 90000) err_last = std::max(err_last, std::abs(f - dh));
  }
  EXPECT_LE(err, 1e-4 * peak) << "max error " << err << " peak " << peak;
  EXPECT_LE(err_last, 1e-4 * peak) << "drift at the end";
}

TEST(Header, TwoPhaseFormIsTheStepWhenUnsaturated) {
  const auto& g = Example();
  const std::string n = g.spec.name;
  const auto v = RunC(g, "two_phase",
                      "int main(void) {\n  " + n + "_dob_state a, b; uint32_t r = 99u; long k; int diff = 0;\n  " + n +
                          "_dob_reset(&a); " + n + "_dob_reset(&b);\n" +
                          "  for (k = 0; k < 20000; ++k) { float u = (float)lcg(&r), y = (float)lcg(&r);\n" +
                          "    float d1 = " + n + "_dob_step(&a, u, y);\n    float d2 = " + n + "_dob_output(&b, u, y);\n" +
                          "    " + n + "_dob_update(&b, u - d2, y);\n    if (d1 != d2 || memcmp(a.x, b.x, sizeof a.x)) diff = 1; }\n" +
                          "  printf(\"%d\\n\", diff);\n  return 0;\n}\n");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], 0.0) << "output + update differ from step (bitwise)";
}

TEST(Header, DoubleVariantCompilesBesideTheFloatOne) {
  const auto& g = Example();
  const std::string h64 = g.dir + "/" + g.spec.name + "_dob_f64.h";
  std::ofstream(h64) << GenerateHeader(g.spec, g.plan, g.gamma, g.f32, true);
  const std::string n = g.spec.name, src = g.dir + "/both.c";
  std::ofstream(src) << "#define " << Upper(n) << "_DOB_IMPLEMENTATION\n#define " << Upper(n)
                     << "_DOB_F64_IMPLEMENTATION\n#include \"" << g.header_path << "\"\n#include \"" << h64 << "\"\n"
                     << "int main(void) { " << n << "_dob_f64_state s; int k, bad = 0; " << n << "_dob_f64_reset(&s);\n"
                     << "  for (k = 0; k < " << Upper(n) << "_DOB_F64_SELF_TEST_N; ++k) { double d = " << n << "_dob_f64_step(&s, "
                     << n << "_dob_f64_self_test_u[k], " << n << "_dob_f64_self_test_y_m[k]) - " << n
                     << "_dob_f64_self_test_d_hat[k]; if (d > 1e-12 || d < -1e-12) bad = 1; }\n  return bad; }\n";
  ASSERT_EQ(Shell("cc -std=c99 -Wall -Wextra -Werror -pedantic -Wconversion -o " + g.dir + "/both " + src), 0);
  EXPECT_EQ(std::system((g.dir + "/both").c_str()), 0) << "double self test";
}

TEST(Header, ByteIdenticalForTheSameSpec) {
  const auto& g = Example();
  std::ifstream a(g.header_path);
  const std::string first((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  EXPECT_EQ(first.find("timestamp"), std::string::npos);
  EXPECT_NE(first.find(g.spec.sha256), std::string::npos);
  // a second, independent design of the same spec
  const auto gp = synth::BuildGeneralizedPlant(g.spec.Models());
  const auto r = synth::SynthesizeDob(gp, g.spec.synthesis);
  const auto parts = synth::SplitDob(r.dob);
  const lft::ModalRealization modal = lft::ModalForm(r.dob);
  const HeaderPlan plan = PlanHeader(g.spec, modal, r.dob, parts);
  EXPECT_EQ(first, GenerateHeader(g.spec, plan, r.gamma, synth::CheckFloat32(gp, modal.ss, r.gamma)));
}

// ---------------------------------------------------------------- tables at every order

// Runs every exported SOS table of the header as a float DF1 cascade in C (the
// buffers sized from the header's own section counts) against the double
// simulation of the part's state space.
void ExpectTablesRunInC(const Generated& g) {
  const std::string n = g.spec.name, N = Upper(n);
  std::string body = "static float run(const float (*c)[5], int ns, float (*w)[4], float x) {\n"
                     "  int k; for (k = 0; k < ns; ++k) { float y = c[k][0]*x + c[k][1]*w[k][0] + c[k][2]*w[k][1] + "
                     "c[k][3]*w[k][2] + c[k][4]*w[k][3];\n"
                     "    w[k][1] = w[k][0]; w[k][0] = x; w[k][3] = w[k][2]; w[k][2] = y; x = y; } return x; }\n"
                     "int main(void) { uint32_t r = 777u; long k;\n";
  std::vector<const ExportedPart*> parts;
  for (const auto& e : g.plan.parts)
    if (e.written()) parts.push_back(&e);
  for (const auto* e : parts)
    body += "  static float w" + e->tag + "[" + N + "_DOB_" + e->tag + "_SECTIONS][4];\n";
  body += "  for (k = 0; k < 30000; ++k) { float x = (float)lcg(&r);\n";
  for (const auto* e : parts)
    body += "    printf(\"%.9g \", (double)run(" + n + "_dob_" + e->tag + "_sos, " + N + "_DOB_" + e->tag + "_SECTIONS, w" +
            e->tag + ", x));\n";
  body += "    printf(\"\\n\"); }\n  return 0; }\n";
  const auto v = RunC(g, "sos", body);
  ASSERT_EQ(v.size(), 30000 * parts.size());
  for (size_t p = 0; p < parts.size(); ++p) {
    const lft::StateSpace& s = parts[p]->part->ss;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(s.order());
    uint32_t r = 777u;
    double peak = 0, err = 0;
    for (int k = 0; k < 30000; ++k) {
      const double u = static_cast<float>(Lcg(r));
      const double y = (s.C * x)(0) + s.D(0, 0) * u;
      x = (s.A * x + s.B * u).eval();
      peak = std::max(peak, std::abs(y));
      err = std::max(err, std::abs(v[k * parts.size() + p] - y));
    }
    EXPECT_GT(peak, 0.0) << parts[p]->tag;
    EXPECT_LE(err, lft::kTableTolFloat32 * peak) << g.spec.name << " " << parts[p]->tag << " sos in C: error " << err
                                                 << " of peak " << peak;
  }
}

// Every table either passed its checks and is written, or is left out with a
// warning that names it and a HAS_<TAG>_SOS 0 macro (and no array) in the
// header. all_written: the spec's tables must all pass (as they did when a
// failed table refused the DOB).
void ExpectPlanChecked(const Generated& g, bool all_written = true) {
  std::ifstream in(g.header_path);
  const std::string h((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string N = Upper(g.spec.name) + "_DOB_";
  for (const auto& e : g.plan.parts) {
    EXPECT_NE(e.part->zpk.gain, 0.0) << g.spec.name << " " << e.tag;
    // a proper part has no more finite zeros than poles; the improper Gn^-1 = -D2/D1 exceeds by at most
    // D1's relative degree, which is below D1's order
    EXPECT_LE(e.part->zpk.zeros.size(),
              e.part->zpk.poles.size() + (e.part->proper ? 0 : g.parts.D1.zpk.poles.size())) << e.tag;
    if (all_written) {
      EXPECT_TRUE(e.check.ok) << g.spec.name << " " << e.tag << ": " << e.check.why;
    }
    const bool has = h.find("#define " + N + "HAS_" + e.tag + "_SOS 1") != std::string::npos;
    EXPECT_EQ(has, e.written()) << g.spec.name << " " << e.tag;
    EXPECT_NE(h.find("#define " + N + "HAS_" + e.tag + "_SOS " + (e.written() ? "1" : "0")), std::string::npos)
        << g.spec.name << " " << e.tag;
    EXPECT_EQ(h.find(g.spec.name + "_dob_" + e.tag + "_sos[") != std::string::npos, e.written()) << e.tag;
    if (e.check.ok) {
      EXPECT_LE(e.check.zpk_error, lft::kTableTolDouble) << g.spec.name << " " << e.tag;
      if (e.filter) {
        EXPECT_LE(e.check.sos_error, lft::kTableTolDouble) << g.spec.name << " " << e.tag;
        EXPECT_LE(e.check.sos_f32_error, lft::kTableTolFloat32) << g.spec.name << " " << e.tag;
        EXPECT_LE(e.check.run_f32_error, lft::kTableTolFloat32) << g.spec.name << " " << e.tag;
      }
    } else {
      bool warned = false;
      for (const auto& w : g.plan.warnings)
        warned = warned || (w.code == "table_omitted" && w.message.find("table " + e.tag + " ") != std::string::npos);
      EXPECT_TRUE(warned) << g.spec.name << " " << e.tag << " failed its check without a warning";
    }
  }
}

TEST(Header, ExampleTablesAreCheckedAndRunInC) {
  const auto& g = Example();
  ExpectPlanChecked(g);
  ExpectTablesRunInC(g);
}

class HighOrderHeader : public ::testing::TestWithParam<int> {};

TEST_P(HighOrderHeader, TablesCheckedModalStepStructuredAndRunInC) {
  const int order = GetParam();
  const Generated g = Generate(testing::FlexibleSpec(order), "o" + std::to_string(order));
  ExpectPlanChecked(g);
  ExpectTablesRunInC(g);
  // D1 is strictly proper (estimator form): its zpk has fewer finite zeros than poles, and its gain is right
  const auto& d1 = g.parts.D1;
  EXPECT_LT(d1.zpk.zeros.size(), d1.zpk.poles.size());
  const lft::FrequencyEvaluator ev(d1.ss);
  const lft::Complex z(std::polar(1.0, 0.3));
  EXPECT_NEAR(std::abs(lft::Evaluate(d1.zpk, z) / ev(z)(0, 0) - 1.0), 0.0, 1e-8);
  // the structured step: block-diagonal modal A, cost from the structure
  ASSERT_TRUE(g.plan.modal.modal);
  const int n = static_cast<int>(g.dob.order());
  EXPECT_EQ(g.plan.modal.n_real + 2 * g.plan.modal.n_pairs, n);
  // the output 3 (D1 u, D2 y_m, the loop factor), the blocks, C x of the new state once
  EXPECT_EQ(g.plan.macs_per_step, 3 + n + 3 * g.plan.modal.n_real + 8 * g.plan.modal.n_pairs);
  EXPECT_LT(g.plan.macs_per_step, (n * n + 3 * n + 3) / 2) << "the structured step costs less than half the dense one";
  std::ifstream in(g.header_path);
  const std::string h((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(h.find("_dob_A["), std::string::npos) << "dense A in a modal header";
  EXPECT_NE(h.find(std::to_string(g.plan.macs_per_step) + " multiplies per step"), std::string::npos);
  // and the step in C still matches the double-precision DOB
  const std::string nm = g.spec.name;
  const auto v = RunC(g, "step", "int main(void) { " + nm + "_dob_state s; uint32_t r = 5u; long k; " + nm +
                                     "_dob_reset(&s);\n  for (k = 0; k < 20000; ++k) { float u = (float)lcg(&r), y = "
                                     "(float)lcg(&r);\n    printf(\"%.9g\\n\", (double)" + nm +
                                     "_dob_step(&s, u, y)); }\n  printf(\"%u\\n\", (unsigned)s.faults); return 0; }\n");
  ASSERT_EQ(v.size(), 20001u);
  EXPECT_EQ(v.back(), 0.0) << "faults on in-range inputs";
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  uint32_t r = 5u;
  double peak = 0, err = 0;
  const lft::StateSpace& K = g.dob;
  for (int k = 0; k < 20000; ++k) {
    const double u = static_cast<float>(Lcg(r)), y = static_cast<float>(Lcg(r));
    const double dh = ((K.C * x)(0) + K.D(0, 0) * u + K.D(0, 1) * y) / (1.0 + K.D(0, 0));
    x = K.A * x + K.B * Eigen::Vector2d(u - dh, y);
    peak = std::max(peak, std::abs(dh));
    err = std::max(err, std::abs(v[k] - dh));
  }
  EXPECT_LE(err, 1e-4 * peak) << "order " << order;
}

INSTANTIATE_TEST_SUITE_P(Orders, HighOrderHeader, ::testing::Values(14, 24, 34, 44));

TEST(Header, RandomSpecsTablesCheckedAndRunInC) {
  std::mt19937 rng(2026);
  for (int order : {2, 3, 5, 7}) {
    const nlohmann::json doc = testing::RandomSpec(rng, order);
    ASSERT_FALSE(doc.is_null());
    const Generated g = Generate(doc, "rnd" + std::to_string(order));
    ExpectPlanChecked(g, /*all_written=*/false);
    ExpectTablesRunInC(g);
  }
}

// ---------------------------------------------------------------- SOS algorithm

TEST(Header, SosTablesMatchTheirModels) {
  const auto& g = Example();
  for (const auto* part : {&g.parts.D1, &g.parts.D2, &g.parts.Q}) {
    const auto sos = lft::ZpkToSos(part->zpk);
    const lft::FrequencyEvaluator ev(part->ss);
    for (double th : {0.001, 0.1, 1.0, 3.0}) {
      const lft::Complex ref = ev(std::polar(1.0, th))(0, 0);
      EXPECT_LE(std::abs(lft::SosResponse(sos, std::polar(1.0, th)) - ref), 1e-8 * (1 + std::abs(ref))) << th;
    }
    // poles nearest the unit circle in the last section (scipy's order)
    if (sos.size() >= 2) {
      auto rad = [](const lft::Section& s) { return std::sqrt(std::abs(s[4])); };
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
  auto sos = lft::ZpkToSos(h);  // 2 / ((z - 0.5)(z - 0.2)) = 2 z^-2 / (1 - 0.7 z^-1 + 0.1 z^-2)
  ASSERT_EQ(sos.size(), 1u);
  const lft::Section want0 = {0.0, 0.0, 2.0, -0.7, 0.1};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(sos[0][i], want0[i], 1e-15) << i;
  h.zeros = {-0.3};
  sos = lft::ZpkToSos(h);  // 2 (z + 0.3) / (...) = (2 z^-1 + 0.6 z^-2) / (...)
  ASSERT_EQ(sos.size(), 1u);
  const lft::Section want1 = {0.0, 2.0, 0.6, -0.7, 0.1};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(sos[0][i], want1[i], 1e-15) << i;
  // three poles, one zero: the section with the zero keeps it, the other has none
  h.poles = {0.9, 0.5, 0.2};
  sos = lft::ZpkToSos(h);
  ASSERT_EQ(sos.size(), 2u);
  for (double th : {0.01, 0.7, 2.5}) {
    const lft::Complex z = std::polar(1.0, th);
    const lft::Complex ref = 2.0 * (z + 0.3) / ((z - 0.9) * (z - 0.5) * (z - 0.2));
    EXPECT_LE(std::abs(lft::SosResponse(sos, z) - ref), 1e-12 * std::abs(ref)) << th;
  }
}

// A model whose first Markov parameter is numerically zero: C B = 1e-16 |C| |B|.
// Its zpk has a zero at infinity there (not a finite root at ~1e16 with the gain
// lost to rounding), and the table check passes; a table built from a zpk with
// the wrong gain fails it.
TEST(Header, NumericallyZeroMarkovParameterIsAZeroAtInfinity) {
  Eigen::MatrixXd A(3, 3), B(3, 1), C(1, 3), D = Eigen::MatrixXd::Zero(1, 1);
  A << 0.9, 0.1, 0.0, -0.1, 0.9, 0.0, 0.0, 0.0, 0.5;
  B << 1.0, 0.0, 1.0;
  C << 1.0, 0.3, -1.0 + 1e-16;  // C B = 1e-16: relative degree 2 to working precision
  const lft::StateSpace s(A, B, C, D, 0.01);
  const lft::Zpk z = lft::SsToZpk(s);
  EXPECT_EQ(z.poles.size(), 3u);
  EXPECT_EQ(z.zeros.size(), 1u);
  for (const auto& r : z.zeros) EXPECT_LT(std::abs(r), 1e3);
  const lft::TableCheck ok = lft::CheckTables(s, z, lft::ZpkToSos(z));
  EXPECT_TRUE(ok.ok) << ok.why;
  lft::Zpk wrong = z;
  wrong.gain *= 1.01;
  const lft::TableCheck bad = lft::CheckTables(s, wrong, lft::ZpkToSos(wrong));
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.why.find("zpk"), std::string::npos) << bad.why;
}

// ---------------------------------------------------------------- in closed loop, in C

// A C program with the plant (double), the spec's PID (parallel form, no
// derivative filter) and the DOB header; `body` is main's.
std::string LoopPrelude(const Generated& g) {
  const auto models = g.spec.Models();
  const lft::StateSpace& G = models.plant;
  const int ng = static_cast<int>(G.order());
  const auto pid = g.spec.json["baseline"]["pid"];
  std::ostringstream o;
  o.precision(17);
  o << "#include <math.h>\n#define NG " << ng << "\nstatic const double GA[NG][NG] = {";
  for (int i = 0; i < ng; ++i) {
    o << (i ? ", {" : "{");
    for (int j = 0; j < ng; ++j) o << (j ? ", " : "") << G.A(i, j);
    o << "}";
  }
  o << "};\nstatic const double GB[NG] = {";
  for (int i = 0; i < ng; ++i) o << (i ? ", " : "") << G.B(i, 0);
  o << "};\nstatic const double GC[NG] = {";
  for (int i = 0; i < ng; ++i) o << (i ? ", " : "") << G.C(0, i);
  o << "};\n#define TS " << g.spec.sample_time << "\n#define KP " << pid.value("kp", 0.0) << "\n#define KI "
    << pid.value("ki", 0.0) << "\n#define KD " << pid.value("kd", 0.0) << "\n"
    << "typedef struct { double x[NG]; } plant;\n"
    << "static double plant_out(const plant *p) { double v = 0; int i; for (i = 0; i < NG; ++i) v += GC[i] * p->x[i]; return v; }\n"
    << "static void plant_step(plant *p, double in) { double xn[NG]; int i, j; for (i = 0; i < NG; ++i) {\n"
    << "  xn[i] = GB[i] * in; for (j = 0; j < NG; ++j) xn[i] += GA[i][j] * p->x[j]; } memcpy(p->x, xn, sizeof xn); }\n"
    << "/* the PID holds (skips) a sample whose error is not finite or beyond the sensor range, as a flight PID does */\n"
    << "#define E_OK(e) (isfinite(e) && fabs(e) <= " << g.plan.input_limit_y << ")\n"
    << "typedef struct { double I, e1; } pid;\n"
    << "static double pid_out(const pid *c, double e) { return E_OK(e) ? KP * e + c->I + KD * (e - c->e1) / TS : c->I; }\n"
    << "static void pid_step(pid *c, double e) { if (E_OK(e)) { c->I += KI * TS * e; c->e1 = e; } }\n";
  return o.str();
}

TEST(Header, BadSamplesNeverPropagateInClosedLoop) {
  const auto& g = Example();
  const std::string n = g.spec.name;
  // two loops side by side, one fed NaN, +Inf and 1e30 in y_m at one sample each; then a corrupted state
  const int settle = static_cast<int>(std::ceil(std::log(0.01) / std::log(g.plan.recursion_radius)));
  const int k_faults[3] = {2000, 2600, 3200}, k_corrupt = 4000, N = 4000 + settle + 2000;
  const auto v = RunC(g, "faults",
                      LoopPrelude(g) + "int main(void) {\n  plant pa = {{0}}, pb = {{0}}; pid ca = {0, 0}, cb = {0, 0};\n  " +
                          n + "_dob_state sa, sb; long k; int nan_ue = 0; double dev = 0, dev_end = 0, peak = 0, dev_samples = 0;\n  " + n +
                          "_dob_reset(&sa); " + n + "_dob_reset(&sb);\n  for (k = 0; k < " + std::to_string(N) +
                          "; ++k) {\n    const double d = k >= 100 ? 0.3 : 0.0;\n    double ya = plant_out(&pa), yb = plant_out(&pb);\n"
                          "    float ym = (float)yb, ua, ub, da, db, uea, ueb;\n"
                          "    if (k == " + std::to_string(k_faults[0]) + ") ym = NAN;\n    if (k == " +
                          std::to_string(k_faults[1]) + ") ym = INFINITY;\n    if (k == " + std::to_string(k_faults[2]) +
                          ") ym = 1e30f;\n    if (k == " + std::to_string(k_corrupt) + ") sb.x[0] = NAN;\n" +
                          "    ua = (float)pid_out(&ca, -ya); ub = (float)pid_out(&cb, -(double)ym);\n"
                          "    da = " + n + "_dob_step(&sa, ua, (float)ya); db = " + n + "_dob_step(&sb, ub, ym);\n"
                          "    uea = ua - da; ueb = ub - db;\n    if (!isfinite(ueb)) nan_ue = 1;\n"
                          "    pid_step(&ca, -ya); pid_step(&cb, -(double)ym);\n"
                          "    plant_step(&pa, uea + d); plant_step(&pb, ueb + d);\n"
                          "    if (fabs(ya) > peak) peak = fabs(ya);\n    if (fabs(yb - ya) > dev) dev = fabs(yb - ya);\n"
                          "    if (k < " + std::to_string(k_corrupt) + " && fabs(yb - ya) > dev_samples) dev_samples = fabs(yb - ya);\n"
                          "    if (k >= " + std::to_string(k_corrupt + settle) + " && fabs(yb - ya) > dev_end) dev_end = fabs(yb - ya);\n  }\n"
                          "  printf(\"%d %u %u %.9g %.9g %.9g %.9g\\n\", nan_ue, (unsigned)sa.faults, (unsigned)sb.faults, peak, dev, dev_end, dev_samples);\n"
                          "  return 0;\n}\n");
  ASSERT_EQ(v.size(), 7u);
  EXPECT_EQ(v[0], 0.0) << "a non-finite u_e reached the plant";
  EXPECT_EQ(v[1], 0.0) << "faults in the clean loop";
  EXPECT_EQ(v[2], 4.0) << "three bad samples and one corrupted state";
  EXPECT_GT(v[3], 0.0);
  // back within 1 % of the fault-free run after the DOB's settling time
  EXPECT_LE(v[5], 0.01 * v[3]) << "peak " << v[3] << ", largest deviation " << v[4] << ", after settling " << v[5];
  // a rejected sample is held, not reset: the three bad samples barely move the loop
  EXPECT_LE(v[6], 0.01 * v[3]) << "deviation caused by the three bad samples";
  std::printf("faults: peak |y| %.4g; deviation from the clean loop: %.3g from the three bad samples, %.3g after the "
              "state reset, %.3g once %d samples later\n", v[3], v[6], v[4], v[5], settle);
}

TEST(Header, SteadyResetEngagesWithoutABump) {
  const auto& g = Example();
  ASSERT_TRUE(g.plan.steady_available);
  const std::string n = g.spec.name;
  // open loop: constant inputs from the steady state leave d_hat where it is
  const auto v = RunC(g, "steady",
                      "int main(void) {\n  " + n + "_dob_state s; long k; float d0 = " + n +
                          "_dob_reset_steady(&s, 0.5f, 0.0f), dmax = 0.0f;\n"
                          "  for (k = 0; k < 1000; ++k) { float d = " + n + "_dob_output(&s, 0.5f + d0, 0.0f); float e = d - d0;\n"
                          "    if (e < 0) e = -e;\n    if (e > dmax) dmax = e;\n    " + n + "_dob_update(&s, 0.5f, 0.0f); }\n"
                          "  printf(\"%.9g %.9g %u\\n\", (double)d0, (double)dmax, (unsigned)s.faults);\n  return 0;\n}\n");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_NEAR(v[0], -0.5, 0.05) << "the DOB explains a held trim as a constant disturbance (D1(1) ~ -1)";
  EXPECT_LE(v[1], 1e-4 * 0.5) << "d_hat moved from the steady state";
  EXPECT_EQ(v[2], 0.0);
  // closed loop: hover at a trim of 0.5 held by the PID integrator (the plant input
  // sees d = -0.5), DOB engaged at k = 0 either from zero or from its steady state
  // with d0 moved out of the integrator
  auto engage = [&](bool steady) {
    const std::string eng = steady ? "  d0 = " + n + "_dob_reset_steady(&s, 0.5f, 0.0f); c.I += d0;\n" : "  " + n + "_dob_reset(&s);\n";
    const auto r = RunC(g, steady ? "engage_steady" : "engage_zero",
                        LoopPrelude(g) + "int main(void) {\n  plant p = {{0}}; pid c = {0.5, 0}; " + n +
                            "_dob_state s; long k; double peak = 0; float d0 = 0;\n" + eng +
                            "  for (k = 0; k < 5000; ++k) { double y = plant_out(&p); float u = (float)pid_out(&c, -y);\n"
                            "    float dh = " + n + "_dob_step(&s, u, (float)y); pid_step(&c, -y); plant_step(&p, (double)(u - dh) - 0.5);\n"
                            "    if (fabs(y) > peak) peak = fabs(y); }\n  printf(\"%.9g\\n\", peak);\n  (void)d0;\n  return 0;\n}\n");
    return r.empty() ? -1.0 : r[0];
  };
  const double bump_zero = engage(false), bump_steady = engage(true);
  std::printf("engagement at a trim of 0.5: peak |y| %.3g from zero, %.3g from the steady state\n", bump_zero, bump_steady);
  EXPECT_GT(bump_zero, 0.1);
  EXPECT_LE(bump_steady, 1e-3 * bump_zero);
}

TEST(Header, TwoPhaseUpdateKeepsTheEstimateUnderSaturation) {
  const auto& g = Example();
  const std::string n = g.spec.name;
  // d = 1.2 against a +-1 actuator for 3 s; the single-phase step winds up, the
  // two-phase form (state updated with the applied command) does not
  const int on = 500, off = on + static_cast<int>(std::lround(3.0 / g.spec.sample_time));
  auto run = [&](bool two_phase) {
    const std::string step = two_phase ? "    dh = " + n + "_dob_output(&s, u, (float)y); ue = sat(u - dh); " + n +
                                             "_dob_update(&s, ue, (float)y);\n"
                                       : "    dh = " + n + "_dob_step(&s, u, (float)y); ue = sat(u - dh);\n";
    return RunC(g, two_phase ? "sat2" : "sat1",
                LoopPrelude(g) + "static float sat(float v) { return v > 1.0f ? 1.0f : v < -1.0f ? -1.0f : v; }\n" +
                    "int main(void) {\n  plant p = {{0}}; pid c = {0, 0}; " + n +
                    "_dob_state s; long k; double dmax = 0, dend = 0, ypeak = 0;\n  " + n + "_dob_reset(&s);\n" +
                    "  for (k = 0; k < " + std::to_string(off + 3000) + "; ++k) { const double d = (k >= " + std::to_string(on) +
                    " && k < " + std::to_string(off) + ") ? 1.2 : 0.0;\n    double y = plant_out(&p); float u = (float)pid_out(&c, -y), dh, ue;\n" +
                    step + "    pid_step(&c, -y); plant_step(&p, (double)ue + d);\n" +
                    "    if (k >= " + std::to_string(on) + " && k < " + std::to_string(off) +
                    " && fabs(dh) > dmax) dmax = fabs(dh);\n    if (k == " + std::to_string(off - 1) +
                    ") dend = dh;\n    if (fabs(y) > ypeak) ypeak = fabs(y); }\n" +
                    "  printf(\"%.9g %.9g %.9g\\n\", dmax, dend, ypeak);\n  return 0;\n}\n");
  };
  const auto one = run(false), two = run(true);
  ASSERT_EQ(one.size(), 3u);
  ASSERT_EQ(two.size(), 3u);
  std::printf("saturation: single-phase d_hat peak %.3g (peak |y| %.3g); two-phase d_hat peak %.3g, at the end %.3g "
              "(peak |y| %.3g)\n", one[0], one[2], two[0], two[1], two[2]);
  EXPECT_LE(two[0], 1.2 * 1.2) << "d_hat overshoots the true d by more than 20 %";
  EXPECT_NEAR(two[1], 1.2, 0.2 * 1.2);
  EXPECT_GT(one[0], 2.0 * two[0]) << "the single-phase step was expected to wind up here";
  EXPECT_LT(two[2], one[2]);
}

// ---------------------------------------------------------------- cross-compiled for the target

bool HaveArmGcc() { return Shell("arm-none-eabi-gcc --version") == 0; }

void ExpectCortexM4Clean(const Generated& g) {
  const std::string n = g.spec.name, src = g.dir + "/m4.c", obj = g.dir + "/m4.o";
  std::ofstream(src) << "#define " << Upper(n) << "_DOB_IMPLEMENTATION\n#include \"" << g.header_path << "\"\n";
  const std::string flags =
      " -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -std=c99 -O2 -Wall -Wextra -Wpedantic "
      "-Wdouble-promotion -Wconversion -Werror ";
  ASSERT_EQ(Shell("arm-none-eabi-gcc" + flags + "-c -o " + obj + " " + src), 0) << "arm-none-eabi-gcc" << flags << src;
  const std::string syms = hinfdob::testing::Capture("arm-none-eabi-nm " + obj);
  EXPECT_EQ(syms.find("__aeabi_d"), std::string::npos) << "double-precision library calls:\n" << syms;
  const std::string dis = hinfdob::testing::Capture("arm-none-eabi-objdump -d " + obj);
  EXPECT_EQ(dis.find(".f64"), std::string::npos) << "f64 instructions";
  for (const char* f : {"_dob_step", "_dob_output", "_dob_update", "_dob_reset"})
    EXPECT_NE(syms.find(n + f), std::string::npos) << f;
}

TEST(Header, CrossCompilesForCortexM4WithoutDoubles) {
  if (!HaveArmGcc()) GTEST_SKIP() << "arm-none-eabi-gcc not installed (make deps installs it)";
  ExpectCortexM4Clean(Example());
  const Generated g24 = Generate(testing::FlexibleSpec(24), "m4_24");
  ExpectCortexM4Clean(g24);
}


// ---------------------------------------------------------------- the fault guard, round 2

// The example with a realistic guard (the mixer's +-1, a velocity sensor's 50 m/s)
// and a high-order spec with the same limits: the reproducers run on both.
std::vector<const Generated*> GuardSpecs() {
  static const Generated ex = [] {
    nlohmann::json d = ExampleDoc();
    d["export"] = {{"input_limit", {{"u", 1.0}, {"y_m", 50.0}}}};
    return Generate(d, "guard_ex");
  }();
  static const Generated hi = [] {
    nlohmann::json d = testing::FlexibleSpec(24);
    d["export"] = {{"input_limit", {{"u", 1.0}, {"y_m", 50.0}}}};
    return Generate(d, "guard_24");
  }();
  return {&ex, &hi};
}

// Ordinary saturation under _step: u - d_hat beyond the limit is clamped, not a
// fault; the state keeps moving (it froze for good before: every sample rejected).
TEST(HeaderGuard, StepNeverFreezesUnderSaturation) {
  for (const Generated* gp : GuardSpecs()) {
    const Generated& g = *gp;
    const std::string n = g.spec.name, N = Upper(n) + "_DOB_";
    // d = 1.2 against the +-1 actuator for 3 s (the case: 306 saturated samples froze the DOB)
    const int on = 500, off = on + static_cast<int>(std::lround(3.0 / g.spec.sample_time));
    const std::string ON = std::to_string(on), OFF = std::to_string(off);
    const auto v = RunC(g, "freeze",
                        LoopPrelude(g) + "static float sat(float v) { return v > 1.0f ? 1.0f : v < -1.0f ? -1.0f : v; }\n" +
                            "int main(void) {\n  plant p = {{0}}; pid c = {0, 0}; " + n +
                            "_dob_state s; long k, changes = 0, saturated = 0; float last = 0;\n  " + n + "_dob_reset(&s);\n" +
                            "  for (k = 0; k < " + OFF + " + 3000; ++k) { const double d = (k >= " + ON + " && k < " + OFF +
                            ") ? 1.2 : 0.0;\n"
                            "    double y = plant_out(&p); float u = (float)pid_out(&c, -y), dh, ue;\n"
                            "    dh = " + n + "_dob_step(&s, u, (float)y); ue = sat(u - dh);\n"
                            "    if (k >= " + ON + " && k < " + OFF + " && dh != last) ++changes;\n"
                            "    if (ue != u - dh) ++saturated;\n"
                            "    last = dh;\n"
                            "    pid_step(&c, -y); plant_step(&p, (double)ue + d); }\n"
                            "  printf(\"%ld %u %u %d %ld\\n\", changes, (unsigned)s.faults, (unsigned)" + n + "_dob_health(&s), " + n +
                            "_dob_active(&s), saturated);\n  return 0;\n}\n");
    ASSERT_EQ(v.size(), 5u) << n;
    EXPECT_GT(v[4], 100) << n << ": the actuator was expected to saturate";
    EXPECT_GT(v[0], 0.9 * (off - on)) << n << ": d_hat froze";
    EXPECT_EQ(v[1], 0) << n << ": ordinary saturation counted as faults";
    const unsigned health = static_cast<unsigned>(v[2]);
    EXPECT_TRUE(health & 0x08u) << n << ": HEALTH_CLAMPED";
    EXPECT_FALSE(health & 0x01u) << n << ": nothing was rejected";
    EXPECT_EQ(v[3], 1) << n;
  }
}

// No path returns a non-finite value or one beyond D_HAT_BOUND: a corrupted
// d_hat or C x, with valid and with rejected inputs, in every function.
TEST(HeaderGuard, CorruptedEstimatesNeverLeave) {
  for (const Generated* gp : GuardSpecs()) {
    const Generated& g = *gp;
    const std::string n = g.spec.name, N = Upper(n) + "_DOB_";
    const std::string check = "  if (!(r >= -" + N + "D_HAT_BOUND && r <= " + N + "D_HAT_BOUND)) bad++;\n";
    const auto v = RunC(g, "leak",
                        "#include <math.h>\nint main(void) {\n  " + n + "_dob_state s; float r; int bad = 0, i;\n"
                        "  const float junk[4] = {NAN, INFINITY, -1e30f, 1e30f};\n"
                        "  for (i = 0; i < 4; ++i) {\n"
                        "    " + n + "_dob_reset(&s); s.d_hat = junk[i];\n"
                        "    r = " + n + "_dob_step(&s, NAN, 0.1f);\n" + check +
                        "    " + n + "_dob_reset(&s); s.d_hat = junk[i];\n"
                        "    r = " + n + "_dob_output(&s, 0.1f, NAN);\n" + check +
                        "    " + n + "_dob_reset(&s); s.cx = junk[i];\n"
                        "    r = " + n + "_dob_output(&s, 0.1f, 0.2f);\n" + check +
                        "    " + n + "_dob_reset(&s); s.cx = junk[i];\n"
                        "    r = " + n + "_dob_step(&s, 0.1f, 0.2f);\n" + check +
                        "    " + n + "_dob_reset(&s);\n"
                        "    r = " + n + "_dob_step(&s, 100.0f * " + N + "INPUT_LIMIT_U, 0.2f);  /* corrupt, not saturation */\n" + check +
                        "    if (s.faults != 1u) bad++;\n"
                        "    " + n + "_dob_reset(&s); s.x[0] = junk[i];\n"
                        "    r = " + n + "_dob_step(&s, 0.1f, 0.2f); r = " + n + "_dob_step(&s, 0.1f, 0.2f);\n" + check +
                        "  }\n  printf(\"%d\\n\", bad);\n  return 0;\n}\n");
    ASSERT_EQ(v.size(), 1u);
    EXPECT_EQ(v[0], 0) << n << ": a non-finite or out-of-bound d_hat left a function";
  }
}

// Two-phase use: NaN in u is counted by _output (faults, HEALTH_REJECTED) and
// the state is held through _update; after MAX_REJECTED in a row the DOB goes
// inactive (d_hat 0) and re-engages on valid inputs from their steady state,
// fading in without a jump of the command.
TEST(HeaderGuard, RejectedRunsGoInactiveAndReengageSmoothly) {
  for (const Generated* gp : GuardSpecs()) {
    const Generated& g = *gp;
    const std::string n = g.spec.name, N = Upper(n) + "_DOB_";
    const auto v = RunC(
        g, "inactive",
        LoopPrelude(g) + "static float sat(float v) { return v > 1.0f ? 1.0f : v < -1.0f ? -1.0f : v; }\n" +
            "int main(void) {\n  plant p = {{0}}; pid c = {0, 0}; " + n +
            "_dob_state s; long k; uint32_t f_mid = 0, h_mid = 0; int act_mid = 1; double jump = 0, last_ue = 0, dh_end = 0;\n"
            "  " + n + "_dob_reset(&s);\n"
            "  for (k = 0; k < 6000; ++k) { const double d = k >= 300 ? 0.2 : 0.0;\n"
            "    double y = plant_out(&p); float u = (float)pid_out(&c, -y), dh, ue;\n"
            "    const int corrupt = k >= 2000 && k < 2100;\n"
            "    dh = " + n + "_dob_output(&s, corrupt ? NAN : u, (float)y); ue = sat((corrupt ? u : u) - dh);\n"
            "    " + n + "_dob_update(&s, ue, (float)y);\n"
            "    if (k == 2099) { f_mid = s.faults; h_mid = " + n + "_dob_health(&s); act_mid = " + n + "_dob_active(&s); }\n"
            "    if (k > 2100 && k < 2100 + 2 * " + N + "REENGAGE_SAMPLES && fabs(ue - last_ue) > jump) jump = fabs(ue - last_ue);\n"
            "    last_ue = ue; dh_end = dh;\n"
            "    pid_step(&c, -y); plant_step(&p, (double)ue + d); }\n"
            "  printf(\"%u %u %d %.9g %.9g %u %d\\n\", (unsigned)f_mid, (unsigned)h_mid, act_mid, jump, dh_end, "
            "(unsigned)" + n + "_dob_health(&s), " + n + "_dob_active(&s));\n  return 0;\n}\n");
    ASSERT_EQ(v.size(), 7u) << n;
    EXPECT_EQ(v[0], 100) << n << ": every NaN sample of u counted";
    const unsigned h = static_cast<unsigned>(v[1]);
    EXPECT_TRUE(h & 0x01u) << n << ": HEALTH_REJECTED";
    EXPECT_EQ((h & 0x04u) != 0, 100 >= g.plan.max_rejected) << n << ": HEALTH_INACTIVE after MAX_REJECTED";
    if (100 >= g.plan.max_rejected) {
      EXPECT_EQ(v[2], 0) << n;
      EXPECT_TRUE(static_cast<unsigned>(v[5]) & 0x10u) << n << ": HEALTH_REENGAGED";
    }
    EXPECT_EQ(v[6], 1) << n << ": active again";
    EXPECT_NEAR(v[4], 0.2, 0.02) << n << ": the estimate is back";
    EXPECT_LT(v[3], 0.01) << n << ": the command jumped re-engaging";
  }
}

// A state beyond its bound restarts from the steady state of the current inputs:
// in a settled loop the estimate and the output barely move (the old reset to
// zero lost the estimate); faults and HEALTH_RESTARTED say it happened.
TEST(HeaderGuard, ARunawayStateRestartsFromTheSteadyState) {
  for (const Generated* gp : GuardSpecs()) {
    const Generated& g = *gp;
    if (!g.plan.steady_available) continue;
    const std::string n = g.spec.name;
    const auto v = RunC(
        g, "restart",
        LoopPrelude(g) +
            "int main(void) {\n  plant pa = {{0}}, pb = {{0}}; pid ca = {0, 0}, cb = {0, 0}; " + n +
            "_dob_state sa, sb; long k; double dev = 0, dh_before = 0, dh_after = 0;\n  " + n + "_dob_reset(&sa); " + n +
            "_dob_reset(&sb);\n"
            "  for (k = 0; k < 8000; ++k) { const double d = 0.2;\n"
            "    double ya = plant_out(&pa), yb = plant_out(&pb); float ua = (float)pid_out(&ca, -ya), ub = (float)pid_out(&cb, -yb), da, db;\n"
            "    if (k == 6000) { sb.x[0] = 1e30f; dh_before = db = sb.d_hat; }\n"
            "    da = " + n + "_dob_step(&sa, ua, (float)ya); db = " + n + "_dob_step(&sb, ub, (float)yb);\n"
            "    if (k == 6002) dh_after = db;\n"
            "    if (fabs(ya - yb) > dev) dev = fabs(ya - yb);\n"
            "    pid_step(&ca, -ya); plant_step(&pa, (double)(ua - da) + d); pid_step(&cb, -yb); plant_step(&pb, (double)(ub - db) + d); }\n"
            "  printf(\"%.9g %.9g %.9g %u %u\\n\", dev, dh_before, dh_after, (unsigned)sb.faults, (unsigned)" + n +
            "_dob_health(&sb));\n  return 0;\n}\n");
    ASSERT_EQ(v.size(), 5u) << n;
    EXPECT_EQ(v[3], 1) << n;
    EXPECT_TRUE(static_cast<unsigned>(v[4]) & 0x02u) << n << ": HEALTH_RESTARTED";
    EXPECT_NEAR(v[2], v[1], 0.05 * std::abs(v[1])) << n << ": the estimate survives the restart";
    EXPECT_LT(v[0], 0.01) << n << ": the restart moved the output";
  }
}

// The health word is separate from faults, sticky until cleared; _reset_steady
// keeps both (it used to clear faults); _check_rate and the design's identity.
TEST(HeaderGuard, HealthIdentityAndRate) {
  const Generated& g = *GuardSpecs()[0];
  const std::string n = g.spec.name, N = Upper(n) + "_DOB_";
  const auto v = RunC(g, "health",
                      "#include <math.h>\nint main(void) {\n  " + n + "_dob_state s; uint32_t h1, h2, h3; unsigned f1;\n  " + n +
                          "_dob_reset(&s);\n  (void)" + n + "_dob_step(&s, NAN, 0.0f);\n  h1 = " + n +
                          "_dob_health(&s);\n  (void)" + n + "_dob_reset_steady(&s, 0.1f, 0.0f);\n  f1 = s.faults;\n  h2 = " + n +
                          "_dob_health(&s);\n  " + n + "_dob_health_clear(&s);\n  h3 = " + n +
                          "_dob_health(&s);\n  printf(\"%u %u %u %u %d %d %d %u\\n\", (unsigned)h1, (unsigned)h2, "
                          "(unsigned)h3, f1, " + n + "_dob_check_rate(" + N + "TS), " + n + "_dob_check_rate(" + N +
                          "TS * 1.02f), " + n + "_dob_check_rate(NAN), (unsigned)(" + n + "_dob_tables_crc32() == " + N +
                          "TABLE_CRC32));\n  return 0;\n}\n");
  ASSERT_EQ(v.size(), 8u);
  EXPECT_EQ(v[0], 1) << "HEALTH_REJECTED alone";
  EXPECT_EQ(v[1], 1) << "sticky through _reset_steady";
  EXPECT_EQ(v[2], 0) << "cleared";
  EXPECT_EQ(v[3], 1) << "_reset_steady keeps the fault count";
  EXPECT_EQ(v[4], 1);
  EXPECT_EQ(v[5], 0);
  EXPECT_EQ(v[6], 0);
  EXPECT_EQ(v[7], 1) << "the CRC of the tables in memory is the macro";
  std::ifstream in(g.header_path);
  const std::string h((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(h.find("#define " + N + "SPEC_SHA256 \"" + g.spec.sha256 + "\""), std::string::npos);
  EXPECT_NE(h.find("#define " + N + "GENERATOR_VERSION \"" HINFDOB_VERSION "\""), std::string::npos);
  EXPECT_EQ(g.plan.crc32_f32, synth::TablesCrc32(g.plan.arrays_f32, false));
  // a flipped bit in one coefficient changes the CRC
  auto arrays = g.plan.arrays_f32;
  arrays[0].values[0] = std::nextafter(static_cast<float>(arrays[0].values[0]), 10.0f);
  EXPECT_NE(synth::TablesCrc32(arrays, false), g.plan.crc32_f32);
}

// The SHA macro is result.json's provenance, written by the same run.
TEST(HeaderGuard, ShaMacroEqualsResultJson) {
  const std::string out = testing::Scratch("sha");
  ASSERT_EQ(Shell(std::string(HINFDOB_BINARY) + " synth " + HINFDOB_SOURCE_DIR "/examples/tailsitter_xc.json --out " + out), 0);
  std::ifstream rj(out + "/result.json");
  const nlohmann::json r = nlohmann::json::parse(rj);
  std::ifstream hin(out + "/tailsitter_xc_dob.h");
  const std::string h((std::istreambuf_iterator<char>(hin)), std::istreambuf_iterator<char>());
  EXPECT_NE(h.find("#define TAILSITTER_XC_DOB_SPEC_SHA256 \"" + r["provenance"]["spec_sha256"].get<std::string>() + "\""),
            std::string::npos);
  EXPECT_EQ(r["header"]["table_crc32"].get<std::string>().size(), 10u);
}

// The cost macro counts every multiply of _step: 3 for the output, the blocks, C x once.
TEST(HeaderGuard, MacsCountEveryMultiplyOnce) {
  for (const Generated* gp : GuardSpecs()) {
    const auto& md = gp->plan.modal;
    const int n = md.n_real + 2 * md.n_pairs;
    EXPECT_EQ(gp->plan.macs_per_step, 3 + n + 3 * md.n_real + 8 * md.n_pairs);
  }
}

// In GNU C mode (gcc's default, where it contracts a*b + c into vfma on a
// Cortex-M4F) the header's functions keep the uncontracted order they were
// checked in.
TEST(HeaderGuard, NoFusedMultiplyAddOnTheTargetInGnuMode) {
  if (!HaveArmGcc()) GTEST_SKIP() << "arm-none-eabi-gcc not installed (make deps installs it)";
  for (const Generated* gp : {&Example(), GuardSpecs()[1]}) {
    const Generated& g = *gp;
    const std::string src = g.dir + "/gnu.c", obj = g.dir + "/gnu.o";
    std::ofstream(src) << "#define " << Upper(g.spec.name) << "_DOB_IMPLEMENTATION\n#include \"" << g.header_path << "\"\n";
    ASSERT_EQ(Shell("arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -O2 -c -o " + obj + " " + src), 0);
    const std::string dis = hinfdob::testing::Capture("arm-none-eabi-objdump -d " + obj);
    EXPECT_EQ(dis.find("vfma"), std::string::npos) << g.spec.name;
    EXPECT_EQ(dis.find("vfms"), std::string::npos) << g.spec.name;
  }
}

// The DF1 tables are run by CMSIS's own source, compiled as the user compiles it:
// the check covers the contracted order too, and it differs from the plain one.
TEST(HeaderGuard, TableRunsAreCheckedWithAndWithoutFma) {
  const auto& g = Example();
  for (const auto& e : g.plan.parts) {
    if (!e.written()) continue;
    std::vector<float> u(5000);
    uint32_t r = 9u;
    for (float& x : u) x = static_cast<float>(Lcg(r));
    const auto a = lft::RunSosDf1Float32(e.check.sos_f32, u, false), b = lft::RunSosDf1Float32(e.check.sos_f32, u, true);
    double diff = 0, peak = 0;
    for (size_t k = 0; k < u.size(); ++k) {
      diff = std::max(diff, std::abs(static_cast<double>(a[k]) - b[k]));
      peak = std::max(peak, std::abs(static_cast<double>(a[k])));
    }
    EXPECT_GT(diff, 0.0) << e.tag << ": the two orders round differently";
    EXPECT_LE(diff, lft::kTableTolFloat32 * peak) << e.tag;
  }
}

}  // namespace
}  // namespace hinfdob::io
