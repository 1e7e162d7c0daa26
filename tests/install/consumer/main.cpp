// Designs the DOB of a spec through the installed library and prints gamma.
#include <cstdio>

#include <hinfdob/io/format/spec.h>
#include <hinfdob/synth/design.h>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const hinfdob::io::Spec spec = hinfdob::io::ParseSpecFile(argv[1]);
  const hinfdob::synth::DobDesign d = hinfdob::synth::DesignDob(spec.Models(), spec.synthesis);
  if (!d.ok()) {
    std::fprintf(stderr, "%s\n", d.message.c_str());
    return 1;
  }
  std::printf("%.17g %.17g\n", d.synthesis.gamma, d.synthesis.gamma_lower_bound.value_or(-1.0));
  return 0;
}
