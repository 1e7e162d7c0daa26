// The channel layout of a generalized plant.
#pragma once

namespace hinfdob::synth {

/// P's inputs are [w (nw); u (nu)] and its outputs [z (nz); y (ny)], in that order.
struct Channels {
  int nw = 0, nu = 0, nz = 0, ny = 0;
};

}  // namespace hinfdob::synth
