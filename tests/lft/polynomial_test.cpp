#include "lft/polynomial.h"

#include <gtest/gtest.h>

namespace hinfdob::lft {
namespace {

TEST(Polynomial, RootsOfKnownPolynomials) {
  Eigen::VectorXd p(3);
  p << 1, -3, 2;  // (z-1)(z-2)
  Roots r = PolyRoots(p);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r[0].real(), 1.0, 1e-14);
  EXPECT_NEAR(r[1].real(), 2.0, 1e-14);
  EXPECT_EQ(r[0].imag(), 0.0);
  Eigen::VectorXd q(3);
  q << 2, -2, 1;  // 2 z^2 - 2 z + 1: z = 0.5 +- 0.5i
  r = PolyRoots(q);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r[0].real(), 0.5, 1e-14);
  EXPECT_NEAR(r[0].imag(), 0.5, 1e-14);
  EXPECT_EQ(r[1], std::conj(r[0]));  // exact conjugates
}

TEST(Polynomial, FromRootsInvertsRoots) {
  Roots r{{0.9996, 0}, {-3.184, 0}, {0.2, 0.4}, {0.2, -0.4}, {1.0, 0}};
  Eigen::VectorXd p = PolyFromRoots(r);
  Roots back = PolyRoots(p);
  Roots sorted = r;
  SortRoots(sorted);
  ASSERT_EQ(back.size(), sorted.size());
  for (size_t i = 0; i < back.size(); ++i) EXPECT_NEAR(std::abs(back[i] - sorted[i]), 0.0, 1e-10) << i;
  for (const auto& x : r) EXPECT_NEAR(std::abs(PolyEval(p, x)), 0.0, 1e-12);
}

TEST(Polynomial, MulMatchesEvaluation) {
  Eigen::VectorXd a(3), b(2);
  a << 1, 0.0307, 0.0495;
  b << 1, -0.412;
  Eigen::VectorXd c = PolyMul(a, b);
  for (double x : {-2.0, 0.3, 1.7})
    EXPECT_NEAR(PolyEval(c, x).real(), PolyEval(a, x).real() * PolyEval(b, x).real(), 1e-14);
}

TEST(Polynomial, ConjugateCheck) {
  Roots ok{{0.2, 0.1}, {0.2, -0.1}, {0.5, 0}};
  EXPECT_TRUE(NormalizeConjugates(ok, 1e-12));
  Roots bad{{0.2, 0.1}, {0.5, 0}};
  EXPECT_FALSE(NormalizeConjugates(bad, 1e-12));
}

TEST(Polynomial, RejectsDegenerateInput) {
  EXPECT_THROW(PolyRoots(Eigen::VectorXd()), std::invalid_argument);
  Eigen::VectorXd z(2);
  z << 0, 1;
  EXPECT_THROW(PolyRoots(z), std::invalid_argument);
}

}  // namespace
}  // namespace hinfdob::lft
