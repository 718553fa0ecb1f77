// The attitude filter's gyro bias at rest against closed forms: on a static log the bias
// converges to within the filter's own σ (the errors are consistent with it), and that σ is the
// Riccati solution of the rest-bias measurement.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_sim.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilter;
using attitude::AttitudeFilterParams;

// A static log at 100 Hz: orientation fixed, gyro = b + white noise of the default density,
// fed to the filter with dt = 0.01 s (so that every correction interval is two samples, 0.02 s).
struct StaticRun {
  Eigen::Vector3d error, sigma;
  double rest_time = 0.0;
  double recursion_sigma = 0.0;  // the discrete Riccati recursion of the rest-bias measurement
  double nees = 0.0;             // (b̂ − b)ᵀ P_bb⁻¹ (b̂ − b)
};

StaticRun run_static(const Eigen::Quaterniond& pose, Eigen::Vector3d bias, double duration,
                     std::uint64_t seed, bool random_walk) {
  const AttitudeFilterParams p;
  AttitudeFilter f(p);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const double dt = 0.01;
  const double sg = p.gyro_noise / std::sqrt(dt), sa = 1.5e-3 / std::sqrt(dt);
  const double qb = p.bias_random_walk * p.bias_random_walk,
               rb2 = p.rest_bias_noise * p.rest_bias_noise;
  const double cap = p.bias_sigma_init * p.bias_sigma_init;
  StaticRun r;
  double var = -1.0, interval = 0.0;  // the recursion's variance (−1: not started)
  for (int k = 0; k * dt <= duration; ++k) {
    if (random_walk && k > 0) bias += std::sqrt(qb * dt) * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Vector3d gyro = bias + sg * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Vector3d accel = pose.conjugate() * Eigen::Vector3d(0.0, 0.0, 9.81) +
                                  sa * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const bool started = var >= 0.0;
    f.update(gyro, &accel, k == 0 ? 0.0 : dt);
    if (f.at_rest()) r.rest_time += dt;
    if (!started) {
      if (!f.covariance().isZero(0.0)) var = cap;  // the acquisition ended: the bias prior
      continue;
    }
    interval += dt;
    if (!f.corrected()) continue;
    // P_bb of one axis the tilt does not see: random walk over the interval (below the cap),
    // then the rest measurement z = −δb + n, R = r_b²/T.
    if (var < cap) var += qb * interval;
    if (f.at_rest()) var -= var * var / (var + rb2 / interval);
    interval = 0.0;
  }
  r.error = f.gyro_bias() - bias;
  r.sigma = f.bias_covariance().diagonal().cwiseSqrt();
  r.nees = r.error.dot(f.bias_covariance().ldlt().solve(r.error));
  r.recursion_sigma = std::sqrt(var);
  return r;
}

// The bias after 30 s at rest, level (heading 0.7 rad) and tilted, 25 seeds each; the true
// bias constant, or a random walk of the density the filter assumes (bias_random_walk).
struct BiasStatistics {
  double nees = 0.0;             // mean (b̂ − b)ᵀ P_bb⁻¹ (b̂ − b) per degree of freedom
  double worst_ratio = 0.0;      // max |b̂_i − b_i| / σ_i
  double worst_recursion = 0.0;  // level: max |σ_z / recursion − 1|
  double worst_riccati = 0.0;    // level: max |σ_z / continuous solution − 1|
  double worst_sigma_excess = -1.0;  // max σ_i / continuous solution − 1
};

BiasStatistics bias_statistics(bool is_level, bool random_walk) {
  const AttitudeFilterParams p;
  const Eigen::Quaterniond pose =
      is_level ? Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()))
               : Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()));
  const Eigen::Vector3d bias(0.004, -0.006, 0.003);  // rad/s, 1-2 × the 0.2 °/s prior σ
  const double duration = 30.0, rb = p.rest_bias_noise;
  const double qb = p.bias_random_walk * p.bias_random_walk;
  const double p_inf = rb * std::sqrt(qb), p0 = p.bias_sigma_init * p.bias_sigma_init;
  BiasStatistics b;
  const int runs = 25;
  for (std::uint64_t seed = 1; seed <= runs; ++seed) {
    const StaticRun r = run_static(pose, bias, duration, seed, random_walk);
    const double th = std::tanh(std::sqrt(qb) * r.rest_time / rb);
    const double riccati = std::sqrt(p_inf * (p0 + p_inf * th) / (p_inf + p0 * th));
    EXPECT_GT(r.rest_time, duration - 2.0);  // rest from 1.5 s on
    if (is_level) {
      b.worst_recursion =
          std::max(b.worst_recursion, std::abs(r.sigma(2) / r.recursion_sigma - 1.0));
      b.worst_riccati = std::max(b.worst_riccati, std::abs(r.sigma(2) / riccati - 1.0));
    }
    for (int i = 0; i < 3; ++i) {
      b.worst_sigma_excess = std::max(b.worst_sigma_excess, r.sigma(i) / riccati - 1.0);
      b.worst_ratio = std::max(b.worst_ratio, std::abs(r.error(i) / r.sigma(i)));
    }
    b.nees += r.nees / (3.0 * runs);
  }
  std::printf(
      "%s, %s bias: NEES/dof %.3f, worst |b̂ − b|/σ %.2f; σ over the continuous "
      "solution −1 at most %.2e",
      is_level ? "level" : "tilted", random_walk ? "random-walk" : "constant", b.nees,
      b.worst_ratio, b.worst_sigma_excess);
  if (is_level) {
    std::printf("; σ_z vs the recursion %.2e, vs the continuous solution %.2e", b.worst_recursion,
                b.worst_riccati);
  }
  std::printf("\n");
  return b;
}

TEST(AttitudeBiasAtRest, ConvergesToWithinItsSigmaWhichIsTheRiccatiSolution) {
  // Level, the body z axis is the world vertical: b_z reaches the tilt not at all and is learnt
  // from the rest-bias measurement (4) alone. Its variance follows ṗ = q_b − p²/r_b²
  // (r_b = rest_bias_noise, q_b = bias_random_walk²), whose solution from p0 = bias_sigma_init²
  // is p(t) = p∞ (p0 + p∞ th)/(p∞ + p0 th), th = tanh(√q_b t / r_b), p∞ = r_b √q_b; the
  // filter's own update, discretely, is run_static()'s recursion. The other axes (all three when
  // tilted) also learn from the tilt: their σ can only be smaller.
  for (const bool random_walk : {false, true}) {
    for (const bool is_level : {true, false}) {
      const BiasStatistics b = bias_statistics(is_level, random_walk);
      EXPECT_LE(b.worst_sigma_excess, 1e-3);
      if (is_level) {
        // The estimated attitude is level only to ~1e-4 rad, which couples b_z to the tilt that
        // weakly (measured ≤ 9e-9 relative; 1e-6 asserted). The continuous solution differs by
        // the discretisation over T = 0.02 s against r_b/√q_b = 5.7 s (measured 8.7e-4; 1 %).
        EXPECT_LT(b.worst_recursion, 1e-6);
        EXPECT_LT(b.worst_riccati, 0.01);
      }
      // Within its σ. NEES over 25 runs is χ² with 75 degrees of freedom over 75 if the errors
      // have the covariance P_bb: within [0.55, 1.63] with probability 0.999 (Wilson-Hilferty).
      // For a random walk of the assumed density, that is the test (measured 1.36 level, 1.32
      // tilted). For a constant bias the filter, which expects the walk, is conservative: in
      // steady state an axis learnt at rest alone has an error variance of p∞/2, so NEES/dof
      // ≈ ½·[0.55, 1.63] (measured 0.48 and 0.49). With the former rest_bias_noise 3e-5 (below
      // the gyro's own density) σ was overconfident: errors of 2.1σ RMS.
      const double expected = random_walk ? 1.0 : 0.5;
      EXPECT_GT(b.nees, 0.55 * expected);
      EXPECT_LT(b.nees, 1.63 * expected);
      EXPECT_LT(b.worst_ratio, 4.0);  // of 75 normal errors (measured 2.2 and 3.2)
    }
  }
}

}  // namespace
}  // namespace fusegraph::attitude_test
