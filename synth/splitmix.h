// SplitMix64 (Steele, Lea, Flood 2014): the seeded bit source of the noise
// and of the Monte-Carlo draws; the same numbers on every platform and
// standard library (std::mt19937's distributions differ between them).
#pragma once

namespace hinfdob::synth {

/// Advances state and returns the next 64 random bits.
inline unsigned long long SplitMix64Next(unsigned long long& state) {
  unsigned long long z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Uniform in [0, 1) from 53 random bits.
inline double SplitMix64Uniform(unsigned long long& state) {
  return static_cast<double>(SplitMix64Next(state) >> 11) * 0x1.0p-53;
}

}  // namespace hinfdob::synth
