#include "synth/float32_check.h"

#include <algorithm>
#include <cmath>

#include "lft/analysis.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"
#include "lft/modal_form.h"

namespace hinfdob::synth {

Float32Check CheckFloat32(const GeneralizedPlant& gp, const lft::StateSpace& m, double gamma) {
  Float32Check f;
  const lft::StateSpace kf = lft::RoundToFloat32(m);
  const lft::StateSpace cl = lft::LftLower(gp.P, kf);
  f.spectral_radius = lft::SpectralRadius(cl);
  f.stable = f.spectral_radius < 1.0;
  f.gamma = lft::HinfNorm(cl).value;
  f.gamma_rel_change = std::abs(f.gamma / gamma - 1.0);
  const lft::Roots a = lft::Poles(m), b = lft::Poles(kf);
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) f.max_pole_shift = std::max(f.max_pole_shift, std::abs(a[i] - b[i]));
  return f;
}

bool Float32Check::Accepted() const { return stable && gamma_rel_change <= kFloat32GammaTol; }

}  // namespace hinfdob::synth
