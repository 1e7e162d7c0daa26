// Second-order sections (biquads) of SISO discrete models, and the check that
// a zpk or an SOS table is the model it came from, in double and in float32.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "lft/state_space.h"
#include "lft/transfer_function.h"

namespace hinfdob::lft {

/// One section {b0, b1, b2, a1, a2} of
/// (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2); a cascade is their product.
using Section = std::array<double, 5>;
using SosTable = std::vector<Section>;

/// Sections of a zpk model in scipy's zpk2sos pairing and order (poles nearest
/// the unit circle last, the gain in the first section). Missing zeros of a
/// strictly proper model are zeros at infinity (a delay in the z^-1 form).
SosTable ZpkToSos(const Zpk& h);

/// The cascade's value at z (double precision).
Complex SosResponse(const SosTable& sos, Complex z);

/// The cascade run in float32 as CMSIS-DSP's arm_biquad_cascade_df1_f32 runs it:
/// per section acc = b0 x + b1 x1 + b2 x2 + a1' y1 + a2' y2 with a' = -a, in that
/// order, in float; state (x1, x2, y1, y2) starts at zero. contracted: each
/// "acc + b x" as one fused multiply-add (fmaf), as a compiler that contracts
/// (GCC's default in GNU C mode, on a Cortex-M4F's vfma) builds CMSIS's source.
std::vector<float> RunSosDf1Float32(const SosTable& sos, const std::vector<float>& x, bool contracted = false);

/// Check of the coefficients a model was exported as, against the state space
/// they came from. Frequencies: kTableCheckPoints log-spaced theta in
/// [kTableCheckThetaMin, pi] rad/sample; errors are max |H - H_ss| over the grid
/// divided by the peak |H_ss| on it.
inline constexpr int kTableCheckPoints = 256;
/// 1e-5 rad/sample lies two decades below the slowest pole a DOB has in practice
/// (the disturbance weight's 0.9996: 4e-4 rad/sample).
inline constexpr double kTableCheckThetaMin = 1e-5;
/// Double precision: zpk and sections agree with the state space to this
/// fraction of the peak gain (root-finding and pairing errors are ~1e-10 here).
inline constexpr double kTableTolDouble = 1e-6;
/// Float32: coefficients rounded to float, and the cascade run in float32, to
/// this fraction of the peak (float eps 6e-8 times the sensitivity of poles
/// near z = 1 leaves ~1e-5; a wrong table is off by O(1)).
inline constexpr double kTableTolFloat32 = 1e-4;
/// Samples of the float32 run (a deterministic uniform input in [-0.5, 0.5]).
inline constexpr int kTableRunSamples = 20000;

/// Rounds a table to float32 coefficients and then moves each coefficient by
/// up to kFloat32SearchUlps units in the last place where that lowers the
/// cascade's largest error against `reference` on the check grid (relative to
/// the peak of `reference`). Plain rounding moves poles near z = 1 by up to
/// 1.5e-7 in 1 + a1 + a2, a relative error of 1.5e-7 / |1 - p|^2 at DC; the
/// search picks, among the neighbouring floats, the set whose sums keep the
/// response. Deterministic; the result's entries are all exactly floats.
inline constexpr int kFloat32SearchUlps = 3;
/// Passes of the coordinate search over all coefficients (it stops earlier
/// when a pass changes nothing).
inline constexpr int kFloat32SearchPasses = 4;
SosTable RoundSosToFloat32(const SosTable& sos, const std::function<Complex(Complex)>& reference);

struct TableCheck {
  double peak = 0.0;           ///< max |H_ss| on the grid
  double zpk_error = 0.0;      ///< zpk, double
  double sos_error = 0.0;      ///< sections, double
  double sos_f32_error = 0.0;  ///< sections rounded to float32, frequency response
  double run_f32_error = 0.0;  ///< float32 DF1 run against the double state space, / peak |y|: the larger of the plain and the contracted (fma) run
  /// The float32 coefficients checked (RoundSosToFloat32 of the sections): what
  /// a float header writes. Empty for CheckZpk.
  SosTable sos_f32;
  bool ok = false;
  std::string why;             ///< empty when ok; otherwise which comparison failed and by how much
};

/// Compares a zpk alone with a reference response (for a part exported only as
/// its zpk, e.g. an improper Gn^-1 against -D2/D1 of the DOB): peak, zpk_error,
/// ok and why; the section fields stay 0.
TableCheck CheckZpk(const std::function<Complex(Complex)>& reference, const Zpk& zpk,
                    const std::string& reference_name);

/// Compares zpk and sos with ss (SISO): CheckZpk, then the sections in double,
/// rounded to float32 (RoundSosToFloat32), and run in float32 with those coefficients.
TableCheck CheckTables(const StateSpace& ss, const Zpk& zpk, const SosTable& sos);

}  // namespace hinfdob::lft
