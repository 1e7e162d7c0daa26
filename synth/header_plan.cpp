#include "synth/header_plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "lft/analysis.h"
#include "lft/freq_response.h"

namespace hinfdob::synth {

namespace {
using Eigen::MatrixXd;
using Eigen::VectorXd;
using lft::Complex;

/// (I - A)^-1 is used for the steady-state reset only when the LU's reciprocal
/// condition number is above this: closer to a pole at z = 1 the steady state
/// of float32 inputs is not a number the recursion would hold.
constexpr double kSteadyMinRcond = 1e-12;

// sum_k |A^k B| elementwise for one diagonal block of A (size 1 or 2, or all
// of A when it is not modal); +inf when A is not stable or the sum does not
// converge within the iteration budget. For the modal 2x2 blocks (a scaled
// rotation, ||A^k|| = r^k) the tail bound |X_k| r / (1 - r) added at the end is
// exact; for a dense A it is the asymptotic one.
MatrixXd L1Sums(const MatrixXd& A, const MatrixXd& B) {
  const double inf = std::numeric_limits<double>::infinity();
  const lft::StateSpace blk(A, B, MatrixXd::Zero(0, A.rows()), MatrixXd::Zero(0, B.cols()), 1.0);
  const double r = lft::SpectralRadius(blk);
  if (!(r < 1.0)) return MatrixXd::Constant(B.rows(), B.cols(), inf);
  MatrixXd X = B, S = B.cwiseAbs();
  const double first = B.norm();
  if (first == 0.0) return S;
  const long budget = 1000000000L / static_cast<long>(A.rows() * A.rows() * B.cols());
  for (long k = 0; k < budget; ++k) {
    X = (A * X).eval();
    S += X.cwiseAbs();
    const double tail = X.norm() * r / (1.0 - r);
    if (tail <= kL1TailTol * first) return (S.array() + tail).matrix();
  }
  return MatrixXd::Constant(B.rows(), B.cols(), inf);
}

}  // namespace

uint32_t TablesCrc32(const std::vector<CoefficientArray>& arrays, bool f64) {
  uint32_t crc = 0xFFFFFFFFu;
  auto byte = [&crc](uint32_t b) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  };
  for (const CoefficientArray& a : arrays)
    for (double v : a.values) {
      if (f64) {
        uint64_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        for (int k = 0; k < 8; ++k) byte(static_cast<uint32_t>((bits >> (8 * k)) & 0xFFu));
      } else {
        const float f = static_cast<float>(v);
        uint32_t bits;
        std::memcpy(&bits, &f, sizeof bits);
        for (int k = 0; k < 4; ++k) byte((bits >> (8 * k)) & 0xFFu);
      }
    }
  return crc ^ 0xFFFFFFFFu;
}

void SelfTestInput(int k, double* u, double* y_m) {
  *u = 0.05 + 0.1 * std::sin(0.3 * k);
  *y_m = -0.1 + 0.2 * std::cos(0.17 * k);
}

HeaderPlan PlanHeader(const ExportOptions& x, double ts, const lft::ModalRealization& modal, const lft::StateSpace& dob,
                      const DobParts& parts) {
  HeaderPlan p;
  p.modal = modal;
  const lft::StateSpace& m = p.modal.ss;
  const int n = static_cast<int>(m.order());
  p.input_limit_u = x.input_limit_u;
  p.input_limit_y = x.input_limit_y;
  p.input_limit_given = x.input_limit_given;
  p.max_rejected = x.MaxRejected(ts);
  p.reengage = x.Reengage(ts);
  // Coefficient tables, each checked against its own state space.
  const bool gn_filter = parts.Gn_inv.proper && parts.Gn_inv.stable;
  const struct {
    const char* tag;
    const char* what;
    const SisoPart* part;
    bool filter, requested;
  } defs[] = {{"D1", "D1 (u_e -> d_hat)", &parts.D1, true, x.table_d1},
              {"D2", "D2 (y_m -> d_hat) = Q Gn^-1", &parts.D2, true, x.table_d2},
              {"Q", "Q = -D1", &parts.Q, true, x.table_q},
              {"GN_INV", "Gn^-1 = -D1^-1 D2", &parts.Gn_inv, gn_filter, x.table_gn_inv}};
  for (const auto& d : defs) {
    ExportedPart e;
    e.tag = d.tag;
    e.what = d.what;
    e.part = d.part;
    e.filter = d.filter;
    e.requested = d.requested;
    if (d.filter) {
      e.sos = lft::ZpkToSos(d.part->zpk);
      e.check = lft::CheckTables(d.part->ss, d.part->zpk, e.sos);
    } else if (!d.part->proper) {
      // Only its zpk goes out (result.json): checked against -D2/D1 of the DOB itself.
      e.check = lft::CheckZpk([&dob](Complex z) { return GnInvAt(dob, z); }, d.part->zpk, "-D1^-1 D2");
    } else {
      const lft::FrequencyEvaluator ev(d.part->ss);
      e.check = lft::CheckZpk([&ev](Complex z) { return ev(z)(0, 0); }, d.part->zpk, "the state space");
    }
    if (!e.check.ok && e.requested) {
      const double err = std::max({e.check.zpk_error, e.check.sos_error, e.check.sos_f32_error, e.check.run_f32_error});
      p.warnings.push_back({"table_omitted",
                            "table " + e.tag + (e.filter ? " left out of the header: " : " (zpk in result.json) unverified: ") +
                                e.check.why + "; the DOB's step is checked on its own",
                            std::isfinite(err) ? std::optional<double>(err) : std::nullopt});
    }
    p.parts.push_back(std::move(e));
  }
  if (!x.input_limit_given) {
    char b[220];
    std::snprintf(b, sizeof b,
                  "the fault guard uses the default input limit %g: it catches non-finite samples only; set "
                  "export.input_limit to the mixer's and the sensor's range",
                  ExportOptions::kDefaultInputLimit);
    p.warnings.push_back({"default_input_limit", b, ExportOptions::kDefaultInputLimit});
  }
  // Fault guard: exact peak-to-peak bounds of each state for inputs within the limits.
  p.x_bound = VectorXd::Zero(n);
  std::vector<std::pair<int, int>> blocks;
  if (p.modal.modal) {
    for (int i = 0; i < p.modal.n_real; ++i) blocks.push_back({i, 1});
    for (int k = 0; k < p.modal.n_pairs; ++k) blocks.push_back({p.modal.n_real + 2 * k, 2});
  } else if (n > 0) {
    blocks.push_back({0, n});
  }
  for (const auto& [s0, sz] : blocks) {
    const MatrixXd S = L1Sums(m.A.block(s0, s0, sz, sz), m.B.middleRows(s0, sz));
    for (int i = 0; i < sz; ++i)
      p.x_bound(s0 + i) = kStateBoundMargin * (S(i, 0) * p.input_limit_u + S(i, 1) * p.input_limit_y);
  }
  const double lf = 1.0 / (1.0 + m.D(0, 0));
  p.d_hat_bound = std::max(1.0, std::abs(lf)) *
                  ((n > 0 ? m.C.cwiseAbs().row(0).dot(p.x_bound) : 0.0) + std::abs(m.D(0, 0)) * p.input_limit_u +
                   std::abs(m.D(0, 1)) * p.input_limit_y);
  if (n > 0) {
    const Eigen::FullPivLU<MatrixXd> lu(MatrixXd::Identity(n, n) - m.A);
    p.steady_available = lu.rcond() > kSteadyMinRcond;
    if (p.steady_available) {
      p.xss_u = lu.solve(m.B.col(0));
      p.xss_y = lu.solve(m.B.col(1));
    }
    const lft::StateSpace rec(m.A - lf * m.B.col(0) * m.C, m.B, m.C, m.D, m.Ts);
    p.recursion_radius = lft::SpectralRadius(rec);
  } else {
    p.steady_available = true;
  }
  if (p.steady_available && n > 0) {
    const Eigen::FullPivLU<MatrixXd> lu(MatrixXd::Identity(n, n) - lft::RoundToFloat32(m.A));
    const MatrixXd Bf = lft::RoundToFloat32(m.B);
    p.xss_u_f32 = lu.solve(Bf.col(0));
    p.xss_y_f32 = lu.solve(Bf.col(1));
  }
  // Multiplies of one _step: the output D1 u + D2 y_m and the loop factor (3),
  // the advance per 1x1 block 3, per 2x2 block 8 (4 for the block, 4 for B),
  // dense n^2 + 2n, then C x of the new state once (n), kept for the next output.
  p.macs_per_step = 3 + n + (p.modal.modal ? 3 * p.modal.n_real + 8 * p.modal.n_pairs : n * n + 2 * n);
  // The arrays in the order the header writes them (the float variant's
  // steady state from the rounded coefficients).
  for (const bool f64 : {false, true}) {
    std::vector<CoefficientArray>& a = f64 ? p.arrays_f64 : p.arrays_f32;
    auto vec = [](const VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
    if (p.modal.modal) {
      VectorXd ar(p.modal.n_real), ps(p.modal.n_pairs), pw(p.modal.n_pairs);
      for (int i = 0; i < p.modal.n_real; ++i) ar(i) = m.A(i, i);
      for (int k = 0; k < p.modal.n_pairs; ++k) {
        const int j = p.modal.n_real + 2 * k;
        ps(k) = m.A(j, j);
        pw(k) = m.A(j, j + 1);
      }
      a.push_back({"a_real", vec(ar), 0, false,
                   "x+ = A x + B_u u_e + B_y y_m, A = diag(a_real, [s w; -w s] per pair); d_hat = C x + D [u_e; y_m]"});
      a.push_back({"pair_s", vec(ps), 0, false, ""});
      a.push_back({"pair_w", vec(pw), 0, false, ""});
    } else {
      std::vector<double> A;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) A.push_back(m.A(i, j));
      a.push_back({"A", A, 0, false, "x+ = A x + B_u u_e + B_y y_m (A row-major); d_hat = C x + D [u_e; y_m]"});
    }
    a.push_back({"B_u", n > 0 ? vec(m.B.col(0)) : std::vector<double>{}, 0, false, ""});
    a.push_back({"B_y", n > 0 ? vec(m.B.col(1)) : std::vector<double>{}, 0, false, ""});
    a.push_back({"C", n > 0 ? vec(m.C.row(0).transpose()) : std::vector<double>{}, 0, false, ""});
    a.push_back({"D", {m.D(0, 0), m.D(0, 1)}, 0, false, ""});
    char b[160];
    std::snprintf(b, sizeof b, "fault guard: |x_i| <= x_bound[i] for every input sequence within the limits (x %g)",
                  kStateBoundMargin);
    a.push_back({"x_bound", vec(p.x_bound), 0, false, b});
    if (p.steady_available) {
      const VectorXd& su = f64 ? p.xss_u : p.xss_u_f32;
      const VectorXd& sy = f64 ? p.xss_y : p.xss_y_f32;
      a.push_back({"xss_u", n > 0 ? vec(su) : std::vector<double>{}, 0, false,
                   "steady state for constant inputs: x = xss_u u_e + xss_y y_m, (I - A)^-1 B"});
      a.push_back({"xss_y", n > 0 ? vec(sy) : std::vector<double>{}, 0, false, ""});
    }
    for (const ExportedPart& e : p.parts) {
      if (!e.written()) continue;
      const lft::SosTable& t = f64 ? e.sos : e.check.sos_f32;  // float: the coefficients the check ran
      std::vector<double> v;
      for (const lft::Section& s : t) v.insert(v.end(), {s[0], s[1], s[2], -s[3], -s[4]});
      a.push_back({e.tag + "_sos", v, 5, true, ""});
    }
  }
  p.crc32_f32 = TablesCrc32(p.arrays_f32, false);
  p.crc32_f64 = TablesCrc32(p.arrays_f64, true);
  return p;
}

}  // namespace hinfdob::synth
