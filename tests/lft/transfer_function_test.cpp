#include "lft/transfer_function.h"

#include <gtest/gtest.h>

#include <random>

#include "lft/analysis.h"
#include "test_util.h"

namespace hinfdob::lft {
namespace {

// Agreement between a realization and its zpk, relative to |H|: the realization
// is a cascade of well-conditioned sections, so this is a few ulps times order.
constexpr double kRealizationRelTol = 1e-10;

Zpk RandomZpk(int np, int nz, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto roots = [&](int n, double rmax) {
    Roots r;
    while (static_cast<int>(r.size()) < n) {
      if (n - static_cast<int>(r.size()) >= 2 && u(rng) > 0) {
        Complex c = std::polar(rmax * std::abs(u(rng)), 3.0 * std::abs(u(rng)) + 0.05);
        r.push_back(c);
        r.push_back(std::conj(c));
      } else {
        r.push_back(rmax * u(rng));
      }
    }
    return r;
  };
  Zpk z;
  z.Ts = 0.01;
  z.poles = roots(np, 0.999);
  z.zeros = roots(nz, 2.0);
  z.gain = 0.5 + std::abs(u(rng));
  return z;
}

void ExpectSameResponse(const StateSpace& ss, const Zpk& z, const char* what) {
  for (double th : {0.001, 0.01, 0.1, 0.5, 1.0, 2.0, 3.0}) {
    const Complex p = std::polar(1.0, th);
    const Complex a = testing::DirectEval(ss, p)(0, 0), b = Evaluate(z, p);
    EXPECT_LE(std::abs(a - b), kRealizationRelTol * std::max(1e-3, std::abs(b))) << what << " theta " << th;
  }
}

TEST(TransferFunction, ZpkToSsMatchesZpkOnRandomModels) {
  std::mt19937 rng(7);
  for (int np = 1; np <= 20; ++np) {
    for (int nz : {0, np / 2, np}) {
      const Zpk z = RandomZpk(np, nz, rng);
      const StateSpace ss = ZpkToSs(z);
      EXPECT_EQ(ss.order(), np);
      ExpectSameResponse(ss, z, "random");
    }
  }
}

TEST(TransferFunction, PaperPlantAndIntegrator) {
  Zpk g;
  g.Ts = 0.012;
  g.gain = 0.0055547;
  g.zeros = {-3.184, 0.5806, -0.2115};
  const Complex p = 0.5 * Complex(-0.0307, std::sqrt(4 * 0.0495 - 0.0307 * 0.0307));
  g.poles = {0.412, 0.929, 1.0, p, std::conj(p)};
  SortRoots(g.poles);
  SortRoots(g.zeros);
  const StateSpace ss = ZpkToSs(g);
  ASSERT_EQ(ss.order(), 5);
  ExpectSameResponse(ss, g, "paper plant");
  // (z - 1) G(z) at z = 1 is 0.262 (docs/design/problem.md).
  const Complex z1(1.0 + 1e-7, 0.0);
  EXPECT_NEAR(((z1 - 1.0) * Evaluate(g, z1)).real(), 0.262, 5e-4);
}

TEST(TransferFunction, HighOrderLightlyDampedModesStayAccurate) {
  // An identified plant of order 40: integrator, lightly damped pole/zero pairs
  // near the unit circle spread over frequency (flexible modes). The cascade of
  // sections keeps the response and the poles to near machine precision.
  Zpk z;
  z.Ts = 0.012;
  z.gain = 0.01;
  z.poles = {1.0, 0.929};
  for (int k = 0; k < 19; ++k) {
    const double th = 0.05 + 0.15 * k;
    const Complex p = std::polar(0.995 - 0.0002 * k, th), q = std::polar(0.99 - 0.0003 * k, th * 1.03);
    z.poles.push_back(p);
    z.poles.push_back(std::conj(p));
    if (k < 18) {
      z.zeros.push_back(q);
      z.zeros.push_back(std::conj(q));
    }
  }
  SortRoots(z.poles);
  SortRoots(z.zeros);
  const StateSpace ss = ZpkToSs(z);
  ASSERT_EQ(ss.order(), 40);
  ExpectSameResponse(ss, z, "flexible modes");
  const Roots p = Poles(ss);
  ASSERT_EQ(p.size(), z.poles.size());
  for (size_t i = 0; i < p.size(); ++i) EXPECT_LE(std::abs(p[i] - z.poles[i]), 1e-10) << i;
}

TEST(TransferFunction, ComplexZerosOnRealPoles) {
  Zpk z;
  z.Ts = 0.1;
  z.gain = 2.0;
  z.poles = {0.1, 0.5, 0.7};
  z.zeros = {{0.3, 0.4}, {0.3, -0.4}};
  const StateSpace ss = ZpkToSs(z);
  ExpectSameResponse(ss, z, "complex zeros");
}

TEST(TransferFunction, SsToZpkRoundTrip) {
  std::mt19937 rng(3);
  for (int np = 1; np <= 8; ++np) {
    const Zpk z = RandomZpk(np, np - 1, rng);
    const Zpk back = SsToZpk(ZpkToSs(z));
    ASSERT_EQ(back.poles.size(), z.poles.size());
    ASSERT_EQ(back.zeros.size(), z.zeros.size()) << np;
    EXPECT_NEAR(back.gain, z.gain, 1e-8 * std::abs(z.gain));
    Roots zp = z.poles, zz = z.zeros;
    SortRoots(zp);
    SortRoots(zz);
    for (size_t i = 0; i < zp.size(); ++i) EXPECT_LE(std::abs(back.poles[i] - zp[i]), 1e-8);
    for (size_t i = 0; i < zz.size(); ++i) EXPECT_LE(std::abs(back.zeros[i] - zz[i]), 1e-6);
  }
}

TEST(TransferFunction, TfConversionsAgree) {
  Tf h;
  h.Ts = 0.012;
  h.num = Eigen::VectorXd(2);
  h.num << 34.67, -34.65;
  h.den = Eigen::VectorXd(2);
  h.den << 1, 0.3068;
  const Zpk z = TfToZpk(h);
  EXPECT_NEAR(z.gain, 34.67, 1e-12);
  ASSERT_EQ(z.zeros.size(), 1u);
  EXPECT_NEAR(z.zeros[0].real(), 34.65 / 34.67, 1e-14);
  const Tf back = SsToTf(TfToSs(h));
  ASSERT_EQ(back.num.size(), 2);
  EXPECT_NEAR(back.num[0], 34.67, 1e-10);
  EXPECT_NEAR(back.num[1], -34.65, 1e-10);
  EXPECT_NEAR(back.den[1], 0.3068, 1e-12);
}

TEST(TransferFunction, ImproperThrows) {
  Zpk z;
  z.Ts = 0.1;
  z.gain = 1;
  z.zeros = {0.1, 0.2};
  z.poles = {0.5};
  EXPECT_THROW(ZpkToSs(z), std::invalid_argument);
}

}  // namespace
}  // namespace hinfdob::lft
