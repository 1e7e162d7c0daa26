// The plan of the C header a DOB is exported as, computed with the design:
// the realization the flight code runs, every coefficient array in the order
// the header writes it (and their CRC-32), the fault guard's bounds and run
// limits, the steady-state vectors, the cost of a step, and the check of every
// SOS table against the part it came from. io/codegen only writes it as text.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lft/modal_form.h"
#include "lft/sos.h"
#include "lft/state_space.h"
#include "synth/dob_parts.h"
#include "synth/options.h"
#include "synth/warnings.h"

namespace hinfdob::synth {

/// The fault guard's state bound is this factor times the exact peak-to-peak
/// bound of each state for inputs within the limits (sum_k |e_i' A^k B| L):
/// float32 rounding of the recursion stays far below it, a state that runs
/// away or turns non-finite crosses it.
inline constexpr double kStateBoundMargin = 2.0;
/// The l1 sums stop where the geometric tail of the remaining terms, added to
/// the bound, is below this fraction of the first term.
inline constexpr double kL1TailTol = 1e-9;
/// The baseline's output u may exceed the actuator's range (the PID does not
/// know the mixer saturates): up to this factor times input_limit.u it is
/// clamped, beyond it rejected as corrupt (a unit or memory error, not control).
inline constexpr double kCorruptCommandFactor = 10.0;
/// `_check_rate(dt)` accepts a call period within this fraction of the design's
/// Ts: a 1 % rate error moves every pole's frequency by 1 %, a few tenths of
/// the margins the warnings ask for.
inline constexpr double kRateRelTol = 0.01;

/// One exported part (D1, D2, Q, Gn^-1) as second-order sections, with the
/// check of its zpk and sections against its state space.
struct ExportedPart {
  std::string tag;   ///< "D1", "D2", "Q", "GN_INV"
  std::string what;  ///< comment text
  const SisoPart* part = nullptr;
  bool filter = true;  ///< false: only its zpk is exported (Gn^-1 improper or unstable)
  bool requested = true;  ///< listed in export.tables
  lft::SosTable sos;
  lft::TableCheck check;
  /// The header holds this part's sections: a filter, asked for, and its check passed.
  bool written() const { return filter && requested && check.ok; }
};

/// A named coefficient array of the header, in the order it is written.
struct CoefficientArray {
  std::string name;            ///< identifier suffix: <name>_dob_<name>
  std::vector<double> values;  ///< rows of an SOS table flattened, a1 and a2 negated (CMSIS)
  int columns = 0;             ///< 5 for an SOS table, 0 for a vector
  bool exported = false;       ///< extern (the SOS tables), else static to the implementation
  std::string comment;
};

/// Everything the header holds beyond the spec, computed and checked before a
/// byte is written.
struct HeaderPlan {
  lft::ModalRealization modal;
  std::vector<ExportedPart> parts;
  double input_limit_u = 0.0, input_limit_y = 0.0;
  bool input_limit_given = false;
  int max_rejected = 1;            ///< rejected samples in a row before the DOB goes inactive
  int reengage = 1;                ///< fade-in samples when it re-engages
  Eigen::VectorXd x_bound;         ///< per state (inf where the DOB is not stable)
  double d_hat_bound = 0.0;        ///< |C| x_bound + |D| limits, times the loop factor
  bool steady_available = false;   ///< I - A invertible (no pole at z = 1)
  Eigen::VectorXd xss_u, xss_y;    ///< (I - A)^-1 B_u, (I - A)^-1 B_y
  /// The same from the coefficients rounded to float32: the steady state the float recursion holds.
  Eigen::VectorXd xss_u_f32, xss_y_f32;
  double recursion_radius = 0.0;   ///< spectral radius of the step's recursion A - B_u C / (1 + D1(inf))
  int macs_per_step = 0;           ///< multiplies of one _step (output and advance, C x once)
  /// The coefficient arrays (modal or dense A, B, C, D, bounds, steady state,
  /// the written SOS tables), as the float header writes them, and their
  /// CRC-32 over the float32 (f32) or double (f64) bit patterns.
  std::vector<CoefficientArray> arrays_f32, arrays_f64;
  uint32_t crc32_f32 = 0, crc32_f64 = 0;
  /// One "table_omitted" warning per part whose check failed: its table is left
  /// out of the header (the modal step, the flight path, is checked on its own);
  /// "default_input_limit" when export.input_limit is not given.
  DesignWarnings warnings;
};

/// From the modal form of `dob`: the sections, the guard's bounds and the
/// steady-state vectors, the arrays and their CRCs, and the check of every
/// table (lft::CheckTables; the improper Gn^-1's zpk against -D1^-1 D2 of the
/// DOB itself). A table that fails its check is not written and gets a
/// warning; it never refuses the DOB.
HeaderPlan PlanHeader(const ExportOptions& x, double ts, const lft::ModalRealization& modal, const lft::StateSpace& dob,
                      const DobParts& parts);

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, init and final xor
/// 0xFFFFFFFF) of the arrays' values as float32 (f64: double) bit patterns,
/// each taken least significant byte first: the same on every byte order, as
/// the header's `_tables_crc32()` computes it.
uint32_t TablesCrc32(const std::vector<CoefficientArray>& arrays, bool f64);

/// The self-test input sequence (k = 0..n-1) used in the header and its tests.
void SelfTestInput(int k, double* u, double* y_m);

}  // namespace hinfdob::synth
