#include "fusegraph/sim/signals.hpp"

#include <numbers>

namespace fusegraph::sim {

HarmonicSum HarmonicSum::multisine(double std_dev, double f_lo, double f_hi, int count,
                                   std::mt19937_64& rng) {
  HarmonicSum sum;
  if (std_dev <= 0.0 || count <= 0) return sum;
  std::uniform_real_distribution<double> frequency(f_lo, f_hi);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
  std::uniform_real_distribution<double> weight(0.5, 1.0);
  std::vector<Harmonic> terms(static_cast<std::size_t>(count));
  double power = 0.0;  // time-average of the square: Σ a²/2
  for (Harmonic& h : terms) {
    h.omega = 2.0 * std::numbers::pi * frequency(rng);
    h.phase = phase(rng);
    h.amplitude = weight(rng);
    power += 0.5 * h.amplitude * h.amplitude;
  }
  const double scale = std_dev / std::sqrt(power);
  for (Harmonic& h : terms) sum.add(h.amplitude * scale, h.omega, h.phase);
  return sum;
}

std::mt19937_64 make_stream(std::uint64_t seed, std::uint64_t stream) {
  // splitmix64 (Steele, Lea & Flood 2014) of seed + stream·golden: decorrelated engine seeds.
  std::uint64_t z = seed + (stream + 1) * 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return std::mt19937_64(z);
}

}  // namespace fusegraph::sim
