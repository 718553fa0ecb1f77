// Properties of the attitude estimator against simulator truth (attitude_sim.hpp):
//  - a constant rotation with a consistent accelerometer integrates exactly, jittered stamps;
//  - the gyro bias converges at rest to within 3σ of the filter's own σ, and that σ is the
//    Riccati solution of the rest-bias measurement;
//  - the inclination error does not depend on the sample rate (100 vs 400 Hz at one noise
//    density), nor much on jitter and drop-outs;
//  - a long gap is re-acquired;
//  - the smoother beats the filter.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_sim.hpp"
#include "attitude_smoother.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilterParams;
using attitude::AttitudeSmoother;

class AttitudeConstantRotation : public ::testing::TestWithParam<Eigen::Vector3d> {};

// q(t) = q0 ⊗ exp(ω t): the body rate is ω at every instant, so every gyro sample is ω, and the
// accelerometer reads q(t − d)⁻¹ (g ẑ) (no dynamic acceleration, no noise) when it lags by d.
// Returns the worst orientation error over 10 s of ±30 % jittered stamps, the heading the first
// sample chose taken out (the estimate is Rz(ψ) ⊗ q(t)), and the tilt of that first estimate.
struct RotationRun {
  double worst = 0.0, worst_after_acquisition = 0.0, tilt0 = 0.0, bias = 0.0;
  int samples = 0;
};
RotationRun rotate(const Eigen::Vector3d& axis, double delay, const AttitudeFilterParams& p) {
  const Eigen::Vector3d omega = axis.normalized() * 1.0;  // 1 rad/s
  const Eigen::Quaterniond q0 =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()));
  auto truth = [&](double t) {
    return q0 * Eigen::Quaterniond(Eigen::AngleAxisd(t, omega.normalized()));
  };
  NodeLikeDriver d(p);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> jitter(0.7, 1.3);  // ±30 %
  Eigen::Quaterniond heading = Eigen::Quaterniond::Identity();
  RotationRun r;
  double t = 0.0;
  while (t <= 10.0) {
    const Eigen::Quaterniond q = truth(t);
    const Eigen::Vector3d accel = truth(t - delay).conjugate() * Eigen::Vector3d(0.0, 0.0, 9.81);
    EXPECT_TRUE(d.feed(t, omega, &accel));
    EXPECT_TRUE(d.filter.initialized());
    if (r.samples == 0) {
      // The first sample takes the tilt from the accelerometer and keeps an arbitrary heading:
      // the estimate is Rz(ψ) ⊗ q(0), a pure rotation about the world vertical.
      heading = d.filter.orientation() * q.conjugate();
      r.tilt0 = rotation_vector(heading).head<2>().norm();
      heading = Eigen::Quaterniond(
          Eigen::AngleAxisd(rotation_vector(heading).z(), Eigen::Vector3d::UnitZ()));
    }
    const double e = angle_between(heading.conjugate() * d.filter.orientation(), q);
    r.worst = std::max(r.worst, e);
    if (t > p.acquire + 0.1) r.worst_after_acquisition = std::max(r.worst_after_acquisition, e);
    ++r.samples;
    t += 0.01 * jitter(rng);
  }
  r.bias = d.filter.gyro_bias().norm();
  return r;
}

TEST_P(AttitudeConstantRotation, IntegratesExactlyWithJitteredStamps) {
  AttitudeFilterParams p;
  p.accel_delay = 0.0;  // the accelerometer here has no delay
  const RotationRun r = rotate(GetParam(), 0.0, p);
  std::printf(
      "ω axis [%.2f %.2f %.2f]: %d samples over 10 s, worst orientation error %.2e rad, "
      "initial tilt %.2e rad, bias %.2e rad/s\n",
      GetParam()(0), GetParam()(1), GetParam()(2), r.samples, r.worst, r.tilt0, r.bias);
  // The acquisition's mean force in the gyro frame is g ẑ exactly, the pseudo-velocity stays 0:
  // nothing but the rounding of ~1000 exponentials and of the mean. Measured ≤ 3e-15 rad
  // (tilt0), ≤ 1.6e-14 rad (worst); asserted 1e-12 and 1e-8.
  EXPECT_LT(r.tilt0, 1e-12);
  EXPECT_LT(r.worst, 1e-8);
  EXPECT_LT(r.bias, 1e-10);  // nothing to learn: nothing learnt
}

TEST_P(AttitudeConstantRotation, CompensatesTheAccelerometerDelay) {
  // The accelerometer 2 ms behind the gyro. Not compensated (accel_delay_s 0), the force is
  // rotated with an attitude ω·d = 2 mrad ahead: a constant horizontal force error of up to
  // g·ω·d in the world frame, i.e. a tilt error up to ω·d. Compensated to first order, what is
  // left is the second-order term g·(ωd)²/2: a tilt of (ωd)²/2 = 2e-6 rad.
  const double d = 0.002;
  AttitudeFilterParams off, on;
  off.accel_delay = 0.0;
  on.accel_delay = d;
  const RotationRun r_off = rotate(GetParam(), d, off), r_on = rotate(GetParam(), d, on);
  // The tilt the delay makes: the angle between ω_w × ẑ's rotation... the bound ω·d·|sin θ|,
  // θ between the world-frame rate and the vertical.
  std::printf(
      "ω axis [%.2f %.2f %.2f], accelerometer 2 ms late: worst error after the acquisition "
      "%.2e rad uncompensated, %.2e rad compensated (first sample's tilt %.2e / %.2e rad)\n",
      GetParam()(0), GetParam()(1), GetParam()(2), r_off.worst_after_acquisition,
      r_on.worst_after_acquisition, r_off.tilt0, r_on.tilt0);
  EXPECT_LT(r_on.worst_after_acquisition, 1e-5);
  EXPECT_LT(r_off.worst_after_acquisition, 1.0 * d + 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeConstantRotation,
                         ::testing::Values(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                                           Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 2, 3),
                                           Eigen::Vector3d(-2, 1, -0.5)));

// A static log: orientation fixed, gyro = b + white noise of the default density.
struct StaticRun {
  Eigen::Vector3d error, sigma;
  double rest_time = 0.0;
};

StaticRun run_static(const Eigen::Quaterniond& pose, const Eigen::Vector3d& bias, double duration,
                     std::uint64_t seed) {
  const AttitudeFilterParams p;
  NodeLikeDriver d(p);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const double dt = 0.01;
  const double sg = p.gyro_noise / std::sqrt(dt), sa = 1.5e-3 / std::sqrt(dt);
  StaticRun r;
  for (int k = 0; k * dt <= duration; ++k) {
    const Eigen::Vector3d gyro = bias + sg * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Vector3d accel = pose.conjugate() * Eigen::Vector3d(0.0, 0.0, 9.81) +
                                  sa * Eigen::Vector3d(n(rng), n(rng), n(rng));
    d.feed(k * dt, gyro, &accel);
    if (d.filter.at_rest()) r.rest_time += dt;
  }
  r.error = d.filter.gyro_bias() - bias;
  r.sigma = d.filter.bias_covariance().diagonal().cwiseSqrt();
  return r;
}

TEST(AttitudeBiasAtRest, ConvergesWithinThreeSigmaOfItsOwnSigma) {
  const AttitudeFilterParams p;
  // Level with some heading: the body z axis is the world vertical, so b_z reaches the tilt not
  // at all and is learnt from the rest-bias measurement (4) alone. Its variance then follows
  // ṗ = q_b − p²/r_b² (r_b = rest_bias_noise, q_b = bias_random_walk²), whose solution from a
  // large p is p(t) = r_b √q_b coth(√q_b t / r_b).
  const Eigen::Quaterniond level(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond tilted(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()));
  const Eigen::Vector3d bias(0.004, -0.006, 0.003);  // rad/s, 1-2 × the 0.2 °/s prior σ
  const double duration = 30.0;
  int inside = 0, total = 0;
  double worst_ratio = 0.0;
  for (const bool is_level : {true, false}) {
    const Eigen::Quaterniond& pose = is_level ? level : tilted;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const StaticRun r = run_static(pose, bias, duration, seed);
      const double rb = p.rest_bias_noise, qb = p.bias_random_walk * p.bias_random_walk;
      const double t_rest = r.rest_time;
      const double riccati = std::sqrt(rb * std::sqrt(qb) / std::tanh(std::sqrt(qb) * t_rest / rb));
      std::printf(
          "seed %llu %s: rest %.2f s; |b̂ − b| = [%.2e %.2e %.2e], σ = [%.2e %.2e %.2e] "
          "rad/s, Riccati σ_z %.2e\n",
          static_cast<unsigned long long>(seed), is_level ? "level" : "tilted", t_rest,
          std::abs(r.error(0)), std::abs(r.error(1)), std::abs(r.error(2)), r.sigma(0), r.sigma(1),
          r.sigma(2), riccati);
      EXPECT_GT(t_rest, duration - 2.0);  // rest from 1.5 s on
      if (is_level) {
        EXPECT_NEAR(r.sigma(2) / riccati, 1.0, 0.02);
      }
      for (int i = 0; i < 3; ++i) {
        EXPECT_LT(r.sigma(i), 0.01 * p.bias_sigma_init);  // 100× below the prior: σ is small
        inside += std::abs(r.error(i)) < 3.0 * r.sigma(i);
        worst_ratio = std::max(worst_ratio, std::abs(r.error(i)) / r.sigma(i));
        ++total;
      }
    }
  }
  std::printf("|b̂ − b| < 3σ in %d of %d axis-runs, worst |b̂ − b|/σ %.2f\n", inside, total,
              worst_ratio);
  // Measured: worst 1.42σ (σ ≈ 4e-5 rad/s). With the former rest_bias_noise default 3e-5 (below
  // the gyro's own density, 1e-4) σ was 2.3e-5 and the errors up to 4.1σ here (RMS 2.1σ over
  // 100 seeds): 3 of these 24 failed.
  EXPECT_EQ(inside, total);
}

// The walk of the rate, jitter and drop-out comparisons: 3 s of rest, then 57 s of walking, a
// constant bias, noise at the plugin's densities.
ImuOptions walk_options(double rate, std::uint64_t seed) {
  ImuOptions o;
  o.rate = rate;
  o.duration = 60.0;
  o.bias = Eigen::Vector3d(0.004, -0.006, 0.003);
  o.seed = seed;
  return o;
}

TEST(AttitudeRate, InclinationErrorIsTheSameAt100And400Hz) {
  for (const std::uint64_t seed : {1u, 2u}) {
    const Motion motion(walk_config(60.0), seed, 3.0);
    const double e100 = run_filter(simulate(motion, walk_options(100.0, seed))).rms(10.0);
    const double e400 = run_filter(simulate(motion, walk_options(400.0, seed + 100))).rms(10.0);
    std::printf("seed %llu: inclination RMSE %.4f° at 100 Hz, %.4f° at 400 Hz (ratio %.3f)\n",
                static_cast<unsigned long long>(seed), e100 / kDeg, e400 / kDeg, e400 / e100);
    EXPECT_NEAR(e400 / e100, 1.0, 0.10);  // measured 0.991 and 0.993
    EXPECT_LT(e100, 1.0 * kDeg);
  }
}

TEST(AttitudeRate, JitterAndDropOutsCostLittle) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const Motion motion(walk_config(60.0), seed, 3.0);
    ImuOptions o = walk_options(100.0, seed);
    const double regular = run_filter(simulate(motion, o)).rms(10.0);
    o.jitter = 0.2;
    const double jittered = run_filter(simulate(motion, o)).rms(10.0);
    o.drop = 0.3;  // and the jitter
    const double dropped = run_filter(simulate(motion, o)).rms(10.0);
    std::printf(
        "seed %llu: inclination RMSE regular %.4f°, ±20 %% jitter %.4f° (×%.3f), "
        "jitter and 30 %% dropped %.4f° (×%.3f)\n",
        static_cast<unsigned long long>(seed), regular / kDeg, jittered / kDeg, jittered / regular,
        dropped / kDeg, dropped / regular);
    // Measured (seeds 1-4): jitter ×0.997-1.004, jitter and drops ×0.97-1.07. The error is the
    // low-passed dynamic acceleration, which the sampling does not change; the drops add the
    // interpolation's error and take 30 % of the accelerometer samples. Asserted: ×1.05 and
    // ×1.15, twice the largest excess measured. The same filter integrating the held rate over
    // the drop-outs (nominal_dt = 0) measured ×1.08-1.49 (fails for seeds 1-3 here), and one
    // that assumed a fixed 10 ms step ×4-11.
    EXPECT_LT(jittered / regular, 1.05);
    EXPECT_LT(dropped / regular, 1.15);
  }
}

TEST(AttitudeGap, ALongGapIsReacquiredWithinFiveSeconds) {
  const Motion motion(walk_config(50.0), 4, 3.0);
  ImuOptions o = walk_options(100.0, 4);
  o.duration = 50.0;
  const double gap_from = 25.0, gap_to = 28.0;  // 3 s without samples, mid-walk
  const std::vector<ImuSample> data = with_gap(simulate(motion, o), gap_from, gap_to);
  NodeLikeDriver d;
  ErrorTrace e;
  std::int64_t before = -1;
  for (const ImuSample& s : data) {
    if (s.t > gap_from && before < 0) before = d.filter.reacquisitions();
    d.feed(s);
    e.t.push_back(s.t);
    e.error.push_back(inclination_error(d.filter.orientation(), s.truth));
  }
  const double just_after = e.max(gap_to, gap_to + 0.05), after = e.max(gap_to + 5.0, 50.0);
  std::printf(
      "re-acquisitions at the gap %lld; inclination error before %.3f°, right after "
      "%.3f°, max from 5 s after %.3f°\n",
      static_cast<long long>(d.filter.reacquisitions() - before), e.max(10.0, gap_from) / kDeg,
      just_after / kDeg, after / kDeg);
  EXPECT_GE(d.filter.reacquisitions() - before, 1);
  EXPECT_LT(after, 1.0 * kDeg);
}

TEST(AttitudeSmootherAccuracy, IsMoreAccurateThanTheFilter) {
  for (const std::uint64_t seed : {1u, 3u}) {
    const Motion motion(walk_config(60.0), seed, 3.0);
    const std::vector<ImuSample> data = simulate(motion, walk_options(100.0, seed));
    const ErrorTrace filter = run_filter(data);
    AttitudeSmoother smoother;
    for (const ImuSample& d : data) {
      AttitudeSmoother::Sample s;
      s.t = d.t;
      s.gyro = d.gyro;
      s.accel = d.accel;
      s.has_accel = true;
      smoother.add(s);
    }
    smoother.smooth();
    ErrorTrace smoothed;
    for (std::size_t k = 0; k < data.size(); ++k) {
      ASSERT_TRUE(smoother.estimate(k).valid);
      smoothed.t.push_back(data[k].t);
      smoothed.error.push_back(inclination_error(smoother.estimate(k).orientation, data[k].truth));
    }
    const double ef = filter.rms(10.0), es = smoothed.rms(10.0), es_all = smoothed.rms(0.0);
    std::printf(
        "seed %llu: inclination RMSE from 10 s: filter %.4f°, smoother %.4f° (×%.2f); "
        "smoother over the whole log %.4f°\n",
        static_cast<unsigned long long>(seed), ef / kDeg, es / kDeg, es / ef, es_all / kDeg);
    // Measured ×0.89 and ×0.63.
    EXPECT_LT(es, ef);
    EXPECT_LT(es_all, ef);  // even with the start, which the filter is not charged for
  }
}

}  // namespace
}  // namespace fusegraph::attitude_test
