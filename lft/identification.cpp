#include "lft/identification.h"

#include <unsupported/Eigen/FFT>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hinfdob::lft {

namespace {
constexpr double kPi = 3.14159265358979323846;

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

// The fitted points: w (rad/s), the estimate's log magnitude and phase, the weight.
struct Points {
  std::vector<double> w, logmag, phase, weight;
  double ts = 0.0;
};

// The points fitted: coherence >= kFitMinCoherence, weighted by c / (1 - c).
Points CoherentPoints(const FrequencyEstimate& e) {
  Points p;
  p.ts = e.freq_hz.empty() ? 0.0 : 1.0 / (e.segment * e.freq_hz[0]);
  for (size_t i = 0; i < e.freq_hz.size(); ++i) {
    const double c = e.coherence[i];
    if (!(c >= kFitMinCoherence) || std::abs(e.response[i]) <= 0) continue;
    p.w.push_back(2 * kPi * e.freq_hz[i]);
    p.logmag.push_back(std::log(std::abs(e.response[i])));
    p.phase.push_back(std::arg(e.response[i]));
    p.weight.push_back(std::min(c / (1.0 - c), 1e6));
  }
  return p;
}

// The model's log magnitude and phase at w, with the zero-order hold's half
// sample (the estimate is of the sampled system).
void Model(double lnK, double lnT, double tau, double w, double ts, double* logmag, double* phase) {
  const double T = std::exp(lnT);
  *logmag = lnK - std::log(w) - 0.5 * std::log1p(w * w * T * T);
  *phase = -w * (tau + 0.5 * ts) - 0.5 * kPi - std::atan(w * T);
}

// What Eigen's NumericalDiff and LevenbergMarquardt ask of a residual functor.
struct LmFunctor {
  typedef double Scalar;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  typedef Eigen::VectorXd InputType;
  typedef Eigen::VectorXd ValueType;
  typedef Eigen::MatrixXd JacobianType;
};

struct Residual : LmFunctor {
  const Points* p;
  int inputs() const { return 3; }
  int values() const { return static_cast<int>(2 * p->w.size()); }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& r) const {
    for (size_t i = 0; i < p->w.size(); ++i) {
      double lm, ph;
      Model(x(0), x(1), x(2), p->w[i], p->ts, &lm, &ph);
      const double s = std::sqrt(p->weight[i]);
      r(2 * i) = s * (lm - p->logmag[i]);
      r(2 * i + 1) = s * Wrap(ph - p->phase[i]);
    }
    return 0;
  }
};
}  // namespace

FrequencyEstimate WelchEstimate(const std::vector<double>& u, const std::vector<double>& y, double ts, int segment,
                                const std::vector<double>* excitation) {
  if (u.size() != y.size() || (excitation && excitation->size() != u.size()))
    throw std::invalid_argument("WelchEstimate: the signals differ in length");
  if (segment < 8 || (segment & (segment - 1)) != 0) throw std::invalid_argument("WelchEstimate: segment must be a power of two >= 8");
  FrequencyEstimate e;
  e.segment = segment;
  const int half = segment / 2;
  std::vector<double> win(segment);
  for (int k = 0; k < segment; ++k) win[k] = 0.5 - 0.5 * std::cos(2 * kPi * k / segment);
  // the reference signal x: u itself (H1) or the excitation (an instrument)
  const std::vector<double>& xs = excitation ? *excitation : u;
  std::vector<double> pxx(half, 0.0), pyy(half, 0.0);
  std::vector<Complex> pxy(half, 0.0), pxu(half, 0.0);
  Eigen::FFT<double> fft;
  std::vector<double> a(segment), b(segment), c(segment);
  std::vector<Complex> A, B, C;
  auto window = [&](const std::vector<double>& s, size_t start, std::vector<double>& out) {
    double m = 0;
    for (int k = 0; k < segment; ++k) m += s[start + k];
    m /= segment;
    for (int k = 0; k < segment; ++k) out[k] = win[k] * (s[start + k] - m);
  };
  for (size_t start = 0; start + segment <= u.size(); start += half) {
    window(xs, start, a);
    window(y, start, b);
    window(u, start, c);
    fft.fwd(A, a);
    fft.fwd(B, b);
    fft.fwd(C, c);
    for (int k = 1; k < half; ++k) {
      pxx[k] += std::norm(A[k]);
      pyy[k] += std::norm(B[k]);
      pxy[k] += std::conj(A[k]) * B[k];
      pxu[k] += std::conj(A[k]) * C[k];
    }
    ++e.segments;
  }
  if (e.segments == 0) throw std::invalid_argument("WelchEstimate: fewer samples than one segment");
  for (int k = 1; k < half; ++k) {
    e.freq_hz.push_back(k / (segment * ts));
    const Complex den = excitation ? pxu[k] : Complex(pxx[k], 0.0);
    e.response.push_back(std::abs(den) > 0 ? pxy[k] / den : Complex(0.0, 0.0));
    e.coherence.push_back(pxx[k] > 0 && pyy[k] > 0 ? std::norm(pxy[k]) / (pxx[k] * pyy[k]) : 0.0);
  }
  return e;
}

Complex IntegratorLagDelay::At(double w) const {
  const Complex s(0.0, w);
  return K * std::exp(-s * tau) / (s * (T * s + 1.0));
}

IntegratorLagDelay FitIntegratorLagDelay(const FrequencyEstimate& e) {
  IntegratorLagDelay r;
  const Points p = CoherentPoints(e);
  r.points = static_cast<int>(p.w.size());
  if (r.points < 4) return r;
  // coarse grid: T log-spaced, tau in half samples; K in closed form (weighted mean of log magnitudes)
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd x(3);
  for (int it = 0; it < 48; ++it) {
    const double lnT = std::log(1e-3) + (std::log(10.0) - std::log(1e-3)) * it / 47.0;
    for (int jt = 0; jt <= 40; ++jt) {
      const double tau = 0.5 * p.ts * jt;
      double sw = 0, sk = 0;
      for (size_t i = 0; i < p.w.size(); ++i) {
        double lm, ph;
        Model(0.0, lnT, tau, p.w[i], p.ts, &lm, &ph);
        sw += p.weight[i];
        sk += p.weight[i] * (p.logmag[i] - lm);
      }
      const double lnK = sk / sw;
      double cost = 0;
      for (size_t i = 0; i < p.w.size(); ++i) {
        double lm, ph;
        Model(lnK, lnT, tau, p.w[i], p.ts, &lm, &ph);
        cost += p.weight[i] * (std::pow(lm - p.logmag[i], 2) + std::pow(Wrap(ph - p.phase[i]), 2));
      }
      if (cost < best) best = cost, x << lnK, lnT, tau;
    }
  }
  Residual f{{}, &p};
  Eigen::NumericalDiff<Residual> nd(f);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Residual>> lm(nd);
  lm.minimize(x);
  Eigen::VectorXd res(f.values());
  f(x, res);
  Eigen::MatrixXd J(f.values(), 3);
  nd.df(x, J);
  const double dof = std::max(1, f.values() - 3);
  const double s2 = res.squaredNorm() / dof;
  const Eigen::MatrixXd cov = (J.transpose() * J).ldlt().solve(Eigen::MatrixXd::Identity(3, 3)) * s2;
  r.K = std::exp(x(0));
  r.T = std::exp(x(1));
  r.tau = x(2);
  r.sd_K = r.K * std::sqrt(std::max(0.0, cov(0, 0)));
  r.sd_T = r.T * std::sqrt(std::max(0.0, cov(1, 1)));
  r.sd_tau = std::sqrt(std::max(0.0, cov(2, 2)));
  double sw = 0;
  for (double w : p.weight) sw += w;
  r.rms_log_error = std::sqrt(res.squaredNorm() / (2 * sw));
  r.ok = std::isfinite(r.K) && std::isfinite(r.T) && std::isfinite(r.tau) && r.T > 0 && r.K > 0;
  return r;
}

std::string ModelStructure::ToString() const {
  return "integrators=" + std::to_string(integrators) + ",lags=" + std::to_string(lags) + ",zeros=" +
         std::to_string(zeros) + ",pairs=" + std::to_string(pairs) + (delay ? ",delay" : ",nodelay");
}

ModelStructure ParseStructure(const std::string& text) {
  ModelStructure m;
  size_t at = 0;
  while (at <= text.size()) {
    size_t comma = text.find(',', at);
    if (comma == std::string::npos) comma = text.size();
    const std::string term = text.substr(at, comma - at);
    at = comma + 1;
    if (term.empty()) {
      if (comma == text.size()) break;
      throw std::invalid_argument("empty term");
    }
    if (term == "integrator") { m.integrators = 1; continue; }
    if (term == "delay") { m.delay = true; continue; }
    if (term == "nodelay") { m.delay = false; continue; }
    const size_t eq = term.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("unknown term '" + term + "'");
    const std::string key = term.substr(0, eq), val = term.substr(eq + 1);
    if (val.size() != 1 || val[0] < '0' || val[0] > '4') throw std::invalid_argument("'" + term + "': a count 0 to 4");
    const int n = val[0] - '0';
    if (key == "integrators") m.integrators = n;
    else if (key == "lags") m.lags = n;
    else if (key == "zeros") m.zeros = n;
    else if (key == "pairs") m.pairs = n;
    else throw std::invalid_argument("unknown term '" + term + "'");
  }
  if (m.zeros > m.lags + 2 * m.pairs + m.integrators)
    throw std::invalid_argument("more zeros than poles: the model would be improper");
  return m;
}

namespace {
// x = [lnK, lnT_j..., lnTz_i..., (ln w, logit zeta)_k..., tau]
FittedModel FromParameters(const ModelStructure& st, const Eigen::VectorXd& x) {
  FittedModel m;
  m.structure = st;
  int i = 0;
  m.K = std::exp(x(i++));
  for (int j = 0; j < st.lags; ++j) m.lag_T.push_back(std::exp(x(i++)));
  for (int j = 0; j < st.zeros; ++j) m.zero_T.push_back(std::exp(x(i++)));
  for (int j = 0; j < st.pairs; ++j) {
    m.pair_w.push_back(std::exp(x(i++)));
    m.pair_zeta.push_back(1.0 / (1.0 + std::exp(-x(i++))));
  }
  m.tau = st.delay ? x(i++) : 0.0;
  return m;
}

struct StructureResidual : LmFunctor {
  const Points* p;
  ModelStructure st;
  int n = 0;
  int inputs() const { return n; }
  int values() const { return static_cast<int>(2 * p->w.size()); }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& r) const {
    const FittedModel m = FromParameters(st, x);
    for (size_t i = 0; i < p->w.size(); ++i) {
      const Complex hm = m.At(p->w[i]) * std::polar(1.0, -0.5 * p->w[i] * p->ts);  // the hold's half sample
      const double s = std::sqrt(p->weight[i]);
      r(2 * i) = s * (std::log(std::abs(hm)) - p->logmag[i]);
      r(2 * i + 1) = s * Wrap(std::arg(hm) - p->phase[i]);
    }
    return 0;
  }
};
}  // namespace

Complex FittedModel::At(double w) const {
  const Complex s(0.0, w);
  Complex h = K * std::exp(-s * tau);
  for (int k = 0; k < structure.integrators; ++k) h /= s;
  for (double T : lag_T) h /= (T * s + 1.0);
  for (double T : zero_T) h *= (T * s + 1.0);
  for (size_t k = 0; k < pair_w.size(); ++k) h /= (s * s / (pair_w[k] * pair_w[k]) + 2.0 * pair_zeta[k] * s / pair_w[k] + 1.0);
  return h;
}

Zpk FittedModel::ZpkS() const {
  Zpk z;
  z.Ts = 1.0;
  double g = K;
  for (int k = 0; k < structure.integrators; ++k) z.poles.push_back(Complex(0.0, 0.0));
  for (double T : lag_T) z.poles.push_back(Complex(-1.0 / T, 0.0)), g /= T;
  for (double T : zero_T) z.zeros.push_back(Complex(-1.0 / T, 0.0)), g *= T;
  for (size_t k = 0; k < pair_w.size(); ++k) {
    const double w = pair_w[k], zt = pair_zeta[k];
    const Complex p(-zt * w, w * std::sqrt(std::max(0.0, 1 - zt * zt)));
    z.poles.push_back(p), z.poles.push_back(std::conj(p));
    g *= w * w;
  }
  z.gain = g;
  return z;
}

double WindowedNrmse(const StateSpace& m, const std::vector<double>& u, const std::vector<double>& y, int window) {
  const Eigen::Index n = m.order();
  double se = 0, sv = 0, mean = 0;
  for (double v : y) mean += v;
  mean /= std::max<size_t>(1, y.size());
  for (size_t k0 = 0; k0 + static_cast<size_t>(window) <= y.size(); k0 += static_cast<size_t>(window)) {
    // y[k0 + k] = C A^k x0 + (the zero-state response to u): x0 by least squares
    Eigen::MatrixXd O(window, n);
    Eigen::VectorXd r(window);
    Eigen::MatrixXd Ak = Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < window; ++k) {
      O.row(k) = m.C * Ak;
      r(k) = y[k0 + k] - ((m.C * x)(0) + m.D(0, 0) * u[k0 + k]);
      x = (m.A * x + m.B * u[k0 + k]).eval();
      Ak = (m.A * Ak).eval();
    }
    const Eigen::VectorXd x0 = O.colPivHouseholderQr().solve(r);
    const Eigen::VectorXd e = r - O * x0;
    se += e.squaredNorm();
    for (int k = 0; k < window; ++k) sv += (y[k0 + k] - mean) * (y[k0 + k] - mean);
  }
  return sv > 0 ? 1.0 - std::sqrt(se / sv) : 0.0;
}

FittedModel FitStructure(const FrequencyEstimate& e, const ModelStructure& st) {
  FittedModel out;
  out.structure = st;
  const IntegratorLagDelay base = FitIntegratorLagDelay(e);
  const Points p = CoherentPoints(e);
  double wlo = 1e300, whi = 0;
  for (double w : p.w) wlo = std::min(wlo, w), whi = std::max(whi, w);
  out.points = static_cast<int>(p.w.size());
  const int n = 1 + st.lags + st.zeros + 2 * st.pairs + (st.delay ? 1 : 0);
  if (!base.ok || out.points < n + 2) return out;
  Eigen::VectorXd x(n);
  int i = 0;
  x(i++) = std::log(base.K);
  for (int j = 0; j < st.lags; ++j) x(i++) = std::log(base.T / std::pow(4.0, j));
  for (int j = 0; j < st.zeros; ++j) x(i++) = std::log(base.T * 0.5 / std::pow(4.0, j));
  const int pair0 = i;
  i += 2 * st.pairs;
  if (st.delay) x(i++) = base.tau;
  StructureResidual f{{}, &p, st, n};
  Eigen::VectorXd r(f.values());
  // each pair at the best of a log grid over the coherent band (damping 0.1)
  for (int k = 0; k < st.pairs; ++k) {
    double best = 1e300, bw = wlo;
    for (int g = 0; g < 40; ++g) {
      const double w = wlo * std::pow(whi / wlo, g / 39.0);
      Eigen::VectorXd y = x;
      y(pair0 + 2 * k) = std::log(w);
      y(pair0 + 2 * k + 1) = std::log(0.1 / 0.9);
      for (int q = k + 1; q < st.pairs; ++q) y(pair0 + 2 * q) = std::log(whi * 10), y(pair0 + 2 * q + 1) = 0.0;
      f(y, r);
      if (r.squaredNorm() < best) best = r.squaredNorm(), bw = w;
    }
    x(pair0 + 2 * k) = std::log(bw);
    x(pair0 + 2 * k + 1) = std::log(0.1 / 0.9);
  }
  Eigen::NumericalDiff<StructureResidual> nd(f);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<StructureResidual>> lm(nd);
  lm.minimize(x);
  f(x, r);
  Eigen::MatrixXd J(f.values(), n);
  nd.df(x, J);
  const double s2 = r.squaredNorm() / std::max(1, f.values() - n);
  const Eigen::MatrixXd cov = (J.transpose() * J).ldlt().solve(Eigen::MatrixXd::Identity(n, n)) * s2;
  out = FromParameters(st, x);
  out.points = static_cast<int>(p.w.size());
  // values and standard deviations by name (log-parameterized ones by the delta method)
  auto sd = [&](int k) { return std::sqrt(std::max(0.0, cov(k, k))); };
  i = 0;
  out.values.push_back({"K", out.K}), out.sd.push_back({"K", out.K * sd(i++)});
  for (int j = 0; j < st.lags; ++j) {
    const std::string nm = "T" + std::to_string(j + 1);
    out.values.push_back({nm, out.lag_T[j]}), out.sd.push_back({nm, out.lag_T[j] * sd(i++)});
  }
  for (int j = 0; j < st.zeros; ++j) {
    const std::string nm = "Tz" + std::to_string(j + 1);
    out.values.push_back({nm, out.zero_T[j]}), out.sd.push_back({nm, out.zero_T[j] * sd(i++)});
  }
  for (int j = 0; j < st.pairs; ++j) {
    const std::string w = "w" + std::to_string(j + 1), z = "zeta" + std::to_string(j + 1);
    out.values.push_back({w, out.pair_w[j]}), out.sd.push_back({w, out.pair_w[j] * sd(i++)});
    const double zt = out.pair_zeta[j];
    out.values.push_back({z, zt}), out.sd.push_back({z, zt * (1 - zt) * sd(i++)});
  }
  if (st.delay) out.values.push_back({"tau", out.tau}), out.sd.push_back({"tau", sd(i++)});
  double sw = 0;
  for (double w : p.weight) sw += w;
  out.rms_log_error = std::sqrt(r.squaredNorm() / (2 * sw));
  out.ok = std::isfinite(r.squaredNorm()) && out.K > 0;
  return out;
}

MultiplicativeCover CoverModelError(const FrequencyEstimate& e, const std::function<Complex(double)>& model) {
  MultiplicativeCover c;
  c.band_low_hz = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < e.freq_hz.size(); ++i) {
    const double coh = e.coherence[i];
    if (!(coh >= kFitMinCoherence)) continue;
    const double w = 2 * kPi * e.freq_hz[i];
    const double err = std::abs(e.response[i] / model(w) - 1.0);
    const double spread = std::sqrt((1.0 - coh) / (2.0 * std::max(1, e.segments) * coh));
    c.max_error = std::max(c.max_error, err + 2 * spread);
    c.band_low_hz = std::min(c.band_low_hz, e.freq_hz[i]);
    c.band_high_hz = std::max(c.band_high_hz, e.freq_hz[i]);
  }
  if (!std::isfinite(c.band_low_hz)) c.band_low_hz = 0.0;
  c.dc = std::max(kMinModelError, kCoverMargin * c.max_error);
  c.hf = std::max(kUncoveredError, 2 * c.dc);
  c.mag = c.dc < 1.0 ? 1.0 : 0.5 * (c.dc + c.hf);
  c.freq_hz = c.band_high_hz > 0 ? c.band_high_hz : 1.0;
  return c;
}

}  // namespace hinfdob::lft
