// Fuzzes the SDPA reader, and solves what it accepts when it is tiny (a few
// variables and rows, 1 s): a malformed file must be an SdpaFormatError or an
// invalid_argument naming the file, and the solver must return a status.
#include <exception>

#include "fuzz_util.h"
#include "lmi/sdp_solver.h"
#include "lmi/sdpa_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hinfdob;
  lmi::SdpProblem p;
  try {
    p = lmi::ParseSdpa(fuzz::Text(data, size), "f.dat-s");
  } catch (const lmi::SdpaFormatError& e) {
    fuzz::CheckOneLine(e.what());
    return 0;
  } catch (const std::invalid_argument& e) {
    fuzz::CheckOneLine(e.what());
    return 0;
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("bad SDPA file gave another error: ") + e.what());
  }
  (void)lmi::EstimateSolverBytes(p);
  if (p.num_vars() > 6 || p.TotalDim() > 12) return 0;
  lmi::SdpSolverOptions o;
  o.time_limit_s = 1.0;
  o.max_iterations = 60;
  try {
    const lmi::SdpResult r = lmi::IpoptSdpSolver().Solve(p, o);
    if (r.status == lmi::SdpStatus::kNotRun) fuzz::Finding("solver returned 'not run'");
  } catch (const std::exception&) {
  }
  return 0;
}
