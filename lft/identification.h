// Identifying a SISO plant from sampled input/output data: the frequency
// response by Welch's averaged periodograms with its coherence, and a fit of
// the hover velocity channel's structure K e^{-s tau} / (s (T s + 1)) to it
// where the coherence is high (weighted nonlinear least squares, Eigen's
// Levenberg-Marquardt), with the parameters' standard deviations.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "lft/state_space.h"
#include "lft/transfer_function.h"

namespace hinfdob::lft {

/// Welch: segments of `segment` samples (a power of two), Hann-windowed,
/// overlapping by half; H = P_uy / P_uu (the H1 estimator), coherence
/// |P_uy|^2 / (P_uu P_yy). Frequencies k / (segment ts), k = 1 .. segment/2 - 1.
/// In closed loop H1 is biased wherever the measurement noise, fed back through
/// the controller, dominates u (it estimates -1/C there, with coherence 1): with
/// the injected excitation r, H = P_ry / P_ru (r as the instrument, unbiased by
/// the loop) and the coherence is r's with y, how much of y the excitation explains.
struct FrequencyEstimate {
  std::vector<double> freq_hz, coherence;
  std::vector<Complex> response;
  int segments = 0, segment = 0;
};
FrequencyEstimate WelchEstimate(const std::vector<double>& u, const std::vector<double>& y, double ts, int segment,
                                const std::vector<double>* excitation = nullptr);

/// K e^{-s tau} / (s (T s + 1)).
struct IntegratorLagDelay {
  double K = 0.0, T = 0.0, tau = 0.0;
  double sd_K = 0.0, sd_T = 0.0, sd_tau = 0.0;  ///< from the Gauss-Newton covariance at the solution
  double rms_log_error = 0.0;                   ///< of the weighted complex-log residual over the fitted points
  int points = 0;                               ///< frequencies used (coherence >= kFitMinCoherence)
  bool ok = false;
  Complex At(double w) const;                   ///< the model at s = j w
};
/// Points with coherence below this are not fitted (their H1 estimate is
/// dominated by noise or by the loop's feedback).
inline constexpr double kFitMinCoherence = 0.8;
/// Fits log H(jw) (log magnitude and phase, weighted by coherence / (1 -
/// coherence), the inverse of H1's relative variance) over the coherent
/// points: a coarse grid over T and tau (K then in closed form) starts the
/// Levenberg-Marquardt refinement.
IntegratorLagDelay FitIntegratorLagDelay(const FrequencyEstimate& e);

/// A general structure, `--structure`'s grammar: comma-separated terms
/// "integrators=I" (or "integrator": 1; default 1), "lags=L" (real poles
/// 1/(T s + 1); default 1), "zeros=M" (real minimum-phase zeros (T_z s + 1)),
/// "pairs=P" (complex pole pairs 1/(s^2/w^2 + 2 zeta s/w + 1)), "delay" (a
/// delay; "nodelay" none; default: a delay). Orders up to 4 each.
struct ModelStructure {
  int integrators = 1, lags = 1, zeros = 0, pairs = 0;
  bool delay = true;
  std::string ToString() const;
};
/// Throws std::invalid_argument("<what is wrong>").
ModelStructure ParseStructure(const std::string& text);

/// K e^{-s tau} prod (Tz s + 1) / (s^I prod (T s + 1) prod (s^2/w^2 + 2 zeta s/w + 1)).
struct FittedModel {
  ModelStructure structure;
  double K = 0.0, tau = 0.0;
  std::vector<double> lag_T, zero_T, pair_w, pair_zeta;
  /// Each parameter by name ("K", "T1", "Tz1", "w1", "zeta1", "tau") with its standard deviation.
  std::vector<std::pair<std::string, double>> values, sd;
  double rms_log_error = 0.0;
  int points = 0;
  bool ok = false;
  Complex At(double w) const;
  /// The model without its delay as a zpk in s (Ts unused).
  Zpk ZpkS() const;
};
/// Fits the structure as FitIntegratorLagDelay does (the same weights and
/// points), started from the integrator-lag-delay fit, extra lags spread below
/// its T, zeros above it, each pair at the best of a grid over the coherent band.
FittedModel FitStructure(const FrequencyEstimate& e, const ModelStructure& s);

/// A multiplicative weight W_m(s) = (hf s + dc w)/(s + w) (makeweight's form)
/// that covers, at every coherent point, the relative error |H/H_model - 1|
/// plus twice H's statistical spread sqrt((1 - c) / (2 n c)) (n Welch
/// segments, c the coherence): dc = kCoverMargin x the largest of those (at
/// least kMinModelError), |W_m| = 1 at the top of the coherent band, hf =
/// kUncoveredError beyond it (the model is not known there).
inline constexpr double kCoverMargin = 1.2;
inline constexpr double kMinModelError = 0.05;
inline constexpr double kUncoveredError = 2.0;
struct MultiplicativeCover {
  double dc = 0.0, hf = 0.0, freq_hz = 0.0, mag = 0.0;
  double max_error = 0.0;      ///< the largest covered error (before the margin)
  double band_low_hz = 0.0, band_high_hz = 0.0;  ///< the coherent band
};
/// The held-out check in time: the model's simulation against the measured
/// output, 1 - ||y - y_model|| / ||y - mean y|| (MATLAB's "fit", as a
/// fraction), in windows of `window` samples, each started from the initial
/// state that fits its own data best (least squares on the model's free
/// response: an integrating plant's output cannot be simulated from the input
/// alone across a whole log).
double WindowedNrmse(const StateSpace& model, const std::vector<double>& u, const std::vector<double>& y, int window);

MultiplicativeCover CoverModelError(const FrequencyEstimate& e, const std::function<Complex(double)>& model);

}  // namespace hinfdob::lft
