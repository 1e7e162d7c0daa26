#include "lmi/dense_cholesky.h"

extern "C" void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);

namespace hinfdob::lmi::internal {

bool CholeskyInPlace(Eigen::MatrixXd& A) {
  const int n = static_cast<int>(A.rows());
  int info = 0;
  if (n > 0) dpotrf_("L", &n, A.data(), &n, &info);
  return info == 0;
}

Eigen::VectorXd CholeskySolve(const Eigen::MatrixXd& L, const Eigen::VectorXd& v) {
  Eigen::VectorXd y = v;
  const auto T = L.triangularView<Eigen::Lower>();
  T.solveInPlace(y);
  T.transpose().solveInPlace(y);
  return y;
}

}  // namespace hinfdob::lmi::internal
