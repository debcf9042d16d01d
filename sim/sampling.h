// Internal to sim/ (not installed): the random draws and the one geometric helper that scene generation and the
// labels share. Inline so every translation unit draws exactly the same numbers.
#pragma once

#include <cmath>
#include <random>

#include <grasp/sim/synth.h>

namespace grasp::sim {

inline double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * std::generate_canonical<double, 53>(rng);
}
inline int UniformInt(std::mt19937_64& rng, int lo, int hi) {  // inclusive
  return lo + static_cast<int>(std::floor(Uniform(rng, 0, 1) * (hi - lo + 1) - 1e-12));
}

// Highest z of the primitive in the table frame.
double TopHeight(const Primitive& p);

}  // namespace grasp::sim
