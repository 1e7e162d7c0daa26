#include "lmi/dense_lapack.h"

#include <algorithm>
#include <limits>
#include <vector>

extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dsyevr_(const char* jobz, const char* range, const char* uplo, const int* n, double* a, const int* lda,
             const double* vl, const double* vu, const int* il, const int* iu, const double* abstol, int* m, double* w,
             double* z, const int* ldz, int* isuppz, double* work, const int* lwork, int* iwork, const int* liwork,
             int* info);
void dgeqrf_(const int* m, const int* n, double* a, const int* lda, double* tau, double* work, const int* lwork,
             int* info);
void dormqr_(const char* side, const char* trans, const int* m, const int* n, const int* k, const double* a,
             const int* lda, const double* tau, double* c, const int* ldc, double* work, const int* lwork, int* info);
}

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

bool QrInPlace(Eigen::MatrixXd& A, Eigen::VectorXd& tau) {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  tau.resize(std::min(m, n));
  if (m == 0 || n == 0) return true;
  int info = 0, lwork = -1;
  double query = 0.0;
  dgeqrf_(&m, &n, A.data(), &m, tau.data(), &query, &lwork, &info);
  lwork = std::max(1, static_cast<int>(query));
  std::vector<double> work(static_cast<size_t>(lwork));
  dgeqrf_(&m, &n, A.data(), &m, tau.data(), work.data(), &lwork, &info);
  return info == 0;
}

void ApplyQ(const Eigen::MatrixXd& QR, const Eigen::VectorXd& tau, bool transpose, Eigen::VectorXd& v) {
  const int m = static_cast<int>(QR.rows()), k = static_cast<int>(tau.size()), one = 1;
  if (m == 0 || k == 0) return;
  int info = 0, lwork = -1;
  double query = 0.0;
  const char* trans = transpose ? "T" : "N";
  dormqr_("L", trans, &m, &one, &k, QR.data(), &m, tau.data(), v.data(), &m, &query, &lwork, &info);
  lwork = std::max(1, static_cast<int>(query));
  std::vector<double> work(static_cast<size_t>(lwork));
  dormqr_("L", trans, &m, &one, &k, QR.data(), &m, tau.data(), v.data(), &m, work.data(), &lwork, &info);
}

double SmallestEigenvalue(const Eigen::MatrixXd& S) {
  const int n = static_cast<int>(S.rows());
  if (n == 0) return std::numeric_limits<double>::infinity();
  Eigen::MatrixXd A = S;  // destroyed by dsyevr
  const int il = 1, ldz = 1;
  const double vl = 0.0, vu = 0.0, abstol = 0.0;  // abstol 0: LAPACK's default accuracy
  int m = 0, info = 0, lwork = -1, liwork = -1, iquery = 0;
  double z = 0.0, query = 0.0;
  std::vector<double> ws(static_cast<size_t>(n));
  std::vector<int> isuppz(2 * static_cast<size_t>(n));
  dsyevr_("N", "I", "L", &n, A.data(), &n, &vl, &vu, &il, &il, &abstol, &m, ws.data(), &z, &ldz, isuppz.data(),
          &query, &lwork, &iquery, &liwork, &info);
  lwork = std::max(1, static_cast<int>(query));
  liwork = std::max(1, iquery);
  std::vector<double> work(static_cast<size_t>(lwork));
  std::vector<int> iwork(static_cast<size_t>(liwork));
  dsyevr_("N", "I", "L", &n, A.data(), &n, &vl, &vu, &il, &il, &abstol, &m, ws.data(), &z, &ldz, isuppz.data(),
          work.data(), &lwork, iwork.data(), &liwork, &info);
  if (info != 0 || m < 1) return std::numeric_limits<double>::quiet_NaN();
  return ws[0];
}

}  // namespace hinfdob::lmi::internal
