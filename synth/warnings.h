// Warnings about a verified design: what a reviewer should know before the
// header flies (docs/warnings.md lists each code, what it means and what to
// change in the spec). They never change the design; `synth --strict` turns
// any of them into exit 1.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace hinfdob::synth {

struct DesignWarning {
  std::string code;              ///< stable identifier, e.g. "dc_bias"
  std::string message;           ///< one line for the user
  std::optional<double> value;   ///< the measured number the warning is about (none when there is no number)
};

using DesignWarnings = std::vector<DesignWarning>;

}  // namespace hinfdob::synth
