// Real polynomials in z, stored with coefficients in descending powers:
// p(z) = p[0] z^n + p[1] z^(n-1) + ... + p[n].
#pragma once

#include <complex>
#include <vector>

#include <Eigen/Dense>

namespace hinfdob::lft {

using Complex = std::complex<double>;
using Roots = std::vector<Complex>;

/// Evaluates p(z) by Horner's rule.
Complex PolyEval(const Eigen::VectorXd& p, Complex z);

/// Product of two polynomials (coefficient convolution).
Eigen::VectorXd PolyMul(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

/// The roots of p, as the eigenvalues of its balanced companion matrix (p[0] != 0).
/// Conjugate pairs are made exactly conjugate and ordered (re, +im) then (re, -im).
/// Throws std::invalid_argument for an empty polynomial or p[0] == 0.
Roots PolyRoots(const Eigen::VectorXd& p);

/// The monic real polynomial with the given roots. Roots must come in exact
/// conjugate pairs (as NormalizeConjugates gives); the imaginary residue is dropped.
Eigen::VectorXd PolyFromRoots(const Roots& roots);

/// Matches each complex root with its conjugate within `rel_tol` (relative to
/// max(1, |r|)) and replaces the pair by an exact conjugate pair; roots with
/// |Im| <= rel_tol max(1,|r|) become real. Returns false (and leaves `roots`
/// unspecified) when a complex root has no conjugate partner.
bool NormalizeConjugates(Roots& roots, double rel_tol);

/// Sorts roots deterministically: by real part, then by imaginary part
/// (positive member of a conjugate pair first).
void SortRoots(Roots& roots);

}  // namespace hinfdob::lft
