// Smooth signals with analytic derivatives, the building blocks of the simulated motion.
//
// Every motion quantity of the simulator is an explicit function of time whose derivatives are
// known in closed form, so that the body rate and the specific force follow from the orientation
// and the position exactly (ALGORITHM §8.1: "physics must be consistent").
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace fusegraph::sim {

/// a·sin(ω t + φ).
struct Harmonic {
  double amplitude = 0.0;  // unit of the signal
  double omega = 0.0;      // rad/s
  double phase = 0.0;      // rad
};

/// A sum of sinusoids plus a constant; value, first and second derivative in closed form.
class HarmonicSum {
 public:
  HarmonicSum() = default;
  explicit HarmonicSum(double offset) : offset_(offset) {}

  void add(double amplitude, double omega, double phase) {
    if (amplitude != 0.0) terms_.push_back({amplitude, omega, phase});
  }
  double value(double t) const {
    double v = offset_;
    for (const Harmonic& h : terms_) v += h.amplitude * std::sin(h.omega * t + h.phase);
    return v;
  }
  double rate(double t) const {
    double v = 0.0;
    for (const Harmonic& h : terms_) v += h.amplitude * h.omega * std::cos(h.omega * t + h.phase);
    return v;
  }
  /// Band-limited noise as a random multisine: `count` components with frequencies uniform in
  /// [f_lo, f_hi] Hz and uniform phases, scaled so that the time-average std is `std_dev`.
  static HarmonicSum multisine(double std_dev, double f_lo, double f_hi, int count,
                               std::mt19937_64& rng);
  const std::vector<Harmonic>& terms() const { return terms_; }

 private:
  double offset_ = 0.0;
  std::vector<Harmonic> terms_;
};

/// The smooth 0 → 1 profile s(τ) = (1 − cos πτ)/2 on τ ∈ [0, 1] and its derivative ds/dτ.
inline double smooth_step(double tau) { return 0.5 - 0.5 * std::cos(std::numbers::pi * tau); }
inline double smooth_step_rate(double tau) {
  return 0.5 * std::numbers::pi * std::sin(std::numbers::pi * tau);
}

/// Independent, reproducible RNG streams derived from one seed (splitmix64 of seed + stream), so
/// that switching one error source on or off leaves the others' random numbers unchanged.
std::mt19937_64 make_stream(std::uint64_t seed, std::uint64_t stream);

}  // namespace fusegraph::sim
