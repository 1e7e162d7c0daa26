// <name>_dob.h: the DOB for the flight code, float32-safe, fault-guarded,
// every coefficient checked against the model it came from before it is written.
#pragma once

#include <string>
#include <vector>

#include "io/format/spec.h"
#include "lft/modal_form.h"
#include "lft/sos.h"
#include "lft/state_space.h"
#include "synth/dob_parts.h"
#include "synth/float32_check.h"
#include "synth/generalized_plant.h"
#include "synth/warnings.h"

namespace hinfdob::io {

/// The fault guard's state bound is this factor times the exact peak-to-peak
/// bound of each state for inputs within the limits (sum_k |e_i' A^k B| L):
/// float32 rounding of the recursion stays far below it, a state that runs
/// away or turns non-finite crosses it.
inline constexpr double kStateBoundMargin = 2.0;
/// The l1 sums stop where the geometric tail of the remaining terms, added to
/// the bound, is below this fraction of the first term.
inline constexpr double kL1TailTol = 1e-9;

/// One exported part (D1, D2, Q, Gn^-1) as second-order sections, with the
/// check of its zpk and sections against its state space.
struct ExportedPart {
  std::string tag;   ///< "D1", "D2", "Q", "GN_INV"
  std::string what;  ///< comment text
  const synth::SisoPart* part = nullptr;
  bool filter = true;  ///< false: only its zpk is exported (Gn^-1 improper or unstable)
  bool requested = true;  ///< listed in export.tables
  lft::SosTable sos;
  lft::TableCheck check;
  /// The header holds this part's sections: a filter, asked for, and its check passed.
  bool written() const { return filter && requested && check.ok; }
};

/// Everything the header holds beyond the spec, computed and checked before a
/// byte is written.
struct HeaderPlan {
  lft::ModalRealization modal;
  std::vector<ExportedPart> parts;
  double input_limit_u = 0.0, input_limit_y = 0.0;
  Eigen::VectorXd x_bound;         ///< per state (inf where the DOB is not stable)
  double d_hat_bound = 0.0;        ///< |C| x_bound + |D| limits, times the loop factor
  bool steady_available = false;   ///< I - A invertible (no pole at z = 1)
  Eigen::VectorXd xss_u, xss_y;    ///< (I - A)^-1 B_u, (I - A)^-1 B_y
  double recursion_radius = 0.0;   ///< spectral radius of the step's recursion A - B_u C / (1 + D1(inf))
  int macs_per_step = 0;           ///< multiply-adds of one _step
  /// One "table_omitted" warning per part whose check failed: its table is left
  /// out of the header (the modal step, the flight path, is checked on its own);
  /// "default_input_limit" when export.input_limit is not given.
  synth::DesignWarnings warnings;
};

/// From the modal form of `dob`: the sections, the guard's bounds and the
/// steady-state vectors, and the check of every table (lft::CheckTables; the
/// improper Gn^-1's zpk against -D1^-1 D2 of the DOB itself). A table that
/// fails its check is not written and gets a warning; it never refuses the DOB.
HeaderPlan PlanHeader(const Spec& spec, const lft::ModalRealization& modal, const lft::StateSpace& dob,
                      const synth::DobParts& parts);

/// The header text. Deterministic: the same inputs give the same bytes.
/// Identifiers start with <name>_dob (float) or <name>_dob_f64 (f64 = true,
/// literals "%.17g", for flight computers with a double FPU).
std::string GenerateHeader(const Spec& spec, const HeaderPlan& plan, double gamma, const synth::Float32Check& f32,
                           bool f64 = false);

/// result.json's "header": file names, realization, guard limits, cost and the
/// table checks (errors as fractions of each part's peak gain).
nlohmann::json HeaderJson(const Spec& spec, const HeaderPlan& plan);

/// <name>_dob.c (export.source_file): the translation unit that holds the tables
/// and functions, for firmware that includes the header in several files.
std::string GenerateSource(const Spec& spec, bool f64 = false);

/// "%.9g" of v rounded to float, as a C float literal (always a '.' or exponent, 'f' suffix).
std::string F(double v);

/// The self-test input sequence (k = 0..n-1) used in the header and its tests.
void SelfTestInput(int k, double* u, double* y_m);

}  // namespace hinfdob::io
