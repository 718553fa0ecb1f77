// The parts of the attitude plugin on their own:
//  - ErrorCovariance (error_covariance.hpp) against dense 7×7 products: propagate() with a
//    Transition accumulated over several samples against F_N ⋯ F_1 P (F_N ⋯ F_1)ᵀ,
//    add_process_noise() against a fine numerical integration of ∫ Φ Q_c Φᵀ over the samples,
//    condition_on_velocity() / condition_on_bias() against the dense Kalman update; and the
//    filter's start at the loop's steady state against the Riccati equation's fixed point;
//  - ButterworthLowpass (lowpass.hpp) against the closed-form step response of
//    ẍ + √2ωẋ + ω²x = ω²u, x(t) = 1 − e^(−σt)(cos νt + sin νt) with σ = ν = ω/√2; against the
//    magnitude response 1/√(1 + (f/f_c)⁴), f_c = ω/2π, in steady state; and, sampled regularly
//    and irregularly, against the continuous-time response to the same input (RK4);
//  - RestDetector (rest_detector.hpp) against a plain implementation (two cascaded first-order
//    smoothers, the exponential evaluated at every sample) on static-then-moving logs, and the
//    rest verdict exactly at min_duration.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "../../plugins/attitude/attitude_filter.hpp"
#include "../../plugins/attitude/error_covariance.hpp"
#include "../../plugins/attitude/lowpass.hpp"
#include "../../plugins/attitude/rest_detector.hpp"
#include "attitude_reference.hpp"
#include "attitude_sim.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilter;
using attitude::AttitudeFilterParams;
using attitude::ButterworthLowpass;
using attitude::ErrorCovariance;
using attitude::RestDetector;
using attitude::RestDetectorParams;

// ---------------------------------------------------------------------------------------------
// ErrorCovariance

// A random covariance with the filter's scales (δv in m/s, ε in rad, δb in rad/s) and full
// correlations: D (L Lᵀ + I) D.
Mat7 random_covariance(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat7 l;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) l(i, j) = n(rng);
  }
  Vec7 d;
  d << 0.3, 0.2, 2e-3, 3e-3, 1e-3, 2e-3, 4e-4;
  return d.asDiagonal() * (l * l.transpose() + Mat7::Identity()) * d.asDiagonal();
}

ErrorCovariance blocks_of(const Mat7& p) {
  ErrorCovariance c;
  c.vv = p.block<2, 2>(0, 0);
  c.ve = p.block<2, 2>(0, 2);
  c.vb = p.block<2, 3>(0, 4);
  c.ee = p.block<2, 2>(2, 2);
  c.eb = p.block<2, 3>(2, 4);
  c.bb = p.block<3, 3>(4, 4);
  return c;
}

// max |a_ij − b_ij| / √(b_ii b_jj): each entry against its own scale.
double scaled_difference(const Mat7& a, const Mat7& b) {
  double worst = 0.0;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) {
      worst = std::max(worst, std::abs(a(i, j) - b(i, j)) / std::sqrt(b(i, i) * b(j, j)));
    }
  }
  return worst;
}

// exp(A h) by its Taylor series to 12 terms (not assuming A³ = 0).
Mat7 dense_exp(const Mat7& a, double h) {
  Mat7 sum = Mat7::Identity(), term = Mat7::Identity();
  for (int k = 1; k <= 12; ++k) {
    term = term * a * (h / k);
    sum += term;
  }
  return sum;
}

struct Samples {
  std::vector<double> dt;
  std::vector<Mat7> a;
  double total = 0.0;
};

// n samples of 2-15 ms each at a random attitude.
Samples random_samples(std::mt19937_64& rng, int n, double gravity) {
  std::uniform_real_distribution<double> dt_of(0.002, 0.015);
  std::normal_distribution<double> g(0.0, 1.0);
  Samples s;
  for (int k = 0; k < n; ++k) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
    s.dt.push_back(dt_of(rng));
    s.a.push_back(error_dynamics(gravity, q.toRotationMatrix()));
    s.total += s.dt.back();
  }
  return s;
}

ErrorCovariance::Transition transition_of_samples(const Samples& s, double gravity) {
  ErrorCovariance::Transition f;
  for (std::size_t k = 0; k < s.dt.size(); ++k) {
    // the first two rows of R: −C_k/dt, read back from A_k's ε rows
    f.append(s.dt[k], gravity, -s.a[k].block<2, 3>(2, 4));
  }
  return f;
}

TEST(AttitudeErrorCovariance, PropagateIsTheDenseProductOverTheSamples) {
  const double g = 9.81;
  std::mt19937_64 rng(31);
  double worst_f = 0.0, worst_p = 0.0, worst_asym = 0.0;
  for (const int n : {1, 2, 3, 7, 25}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Samples s = random_samples(rng, n, g);
      const ErrorCovariance::Transition f = transition_of_samples(s, g);
      Mat7 dense = Mat7::Identity();
      for (std::size_t k = 0; k < s.dt.size(); ++k) dense = dense_exp(s.a[k], s.dt[k]) * dense;
      // The Transition's blocks are those of the dense product.
      Mat7 from_blocks = Mat7::Identity();
      from_blocks(0, 3) = f.d;
      from_blocks(1, 2) = -f.d;
      from_blocks.block<2, 3>(0, 4) = f.e;
      from_blocks.block<2, 3>(2, 4) = f.c;
      worst_f = std::max(worst_f, (from_blocks - dense).cwiseAbs().maxCoeff() /
                                      dense.cwiseAbs().maxCoeff());
      const Mat7 p = random_covariance(rng);
      ErrorCovariance c = blocks_of(p);
      c.propagate(f);
      const Mat7 expected = dense * p * dense.transpose();
      const Mat7 got = c.full();
      worst_p = std::max(worst_p, scaled_difference(got, expected));
      worst_asym = std::max(worst_asym, (got - got.transpose()).cwiseAbs().maxCoeff());
    }
  }
  std::printf("Transition vs dense product %.2e; F P Fᵀ block-wise vs dense %.2e (scaled); "
              "asymmetry %.1e\n",
              worst_f, worst_p, worst_asym);
  // Both are the same products in another order: rounding of sums of ≤ 25 terms, ~1e-15
  // measured; 1e-12 asserted. The full matrix is built from one copy of each block.
  EXPECT_LT(worst_f, 1e-12);
  EXPECT_LT(worst_p, 1e-12);
  EXPECT_EQ(worst_asym, 0.0);
}

// ∫₀ᵀ Φ(T, s) Q_c Φ(T, s)ᵀ ds over the samples by the midpoint rule with m points per sample,
// Φ(T, s) = F_n ⋯ F_{j+1} exp(A_j (t_j − s)).
Mat7 integrated_noise(const Samples& s, const Mat7& qc, int m) {
  const std::size_t n = s.dt.size();
  std::vector<Mat7> after(n, Mat7::Identity());
  for (std::size_t j = n - 1; j-- > 0;) {
    after[j] = after[j + 1] * dense_exp(s.a[j + 1], s.dt[j + 1]);
  }
  Mat7 q = Mat7::Zero();
  for (std::size_t j = 0; j < n; ++j) {
    const double h = s.dt[j] / m;
    for (int i = 0; i < m; ++i) {
      const Mat7 phi = after[j] * dense_exp(s.a[j], (i + 0.5) * h);
      q += h * phi * qc * phi.transpose();
    }
  }
  return q;
}

TEST(AttitudeErrorCovariance, ProcessNoiseIsTheIntegralOverTheInterval) {
  const double g = 9.81;
  const AttitudeFilterParams defaults;
  const double q_tilt = defaults.gyro_noise * defaults.gyro_noise;
  const double q_bias = defaults.bias_random_walk * defaults.bias_random_walk;
  std::mt19937_64 rng(32);
  double worst_tilt = 0.0, worst_bias = 0.0, worst_neglected = 0.0, bound_ratio = 0.0;
  for (const int n : {1, 2, 5}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Samples s = random_samples(rng, n, g);
      ErrorCovariance c;  // zero: what is added is Q itself
      c.add_process_noise(s.total, g, q_tilt, 1.0, q_bias, 1.0);
      const Mat7 closed = c.full();
      Mat7 qc_tilt = Mat7::Zero(), qc_bias = Mat7::Zero();
      qc_tilt(2, 2) = qc_tilt(3, 3) = q_tilt;
      qc_bias.bottomRightCorner<3, 3>() = q_bias * Eigen::Matrix3d::Identity();
      const Mat7 tilt = integrated_noise(s, qc_tilt, 400);
      const Mat7 bias = integrated_noise(s, qc_bias, 400);
      // The tilt noise through the double integrator: exact in the closed form.
      Mat7 closed_tilt = closed;
      closed_tilt.bottomRightCorner<3, 3>().setZero();
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
          worst_tilt = std::max(worst_tilt, std::abs(closed_tilt(i, j) - tilt(i, j)) /
                                                std::sqrt(tilt(i, i) * tilt(j, j)));
        }
      }
      EXPECT_EQ(closed_tilt.rightCols<3>().cwiseAbs().maxCoeff(), 0.0);
      // The bias random walk: its own block is q_b·T exactly; its coupling into ε and δv over
      // the interval (−½ R_xy q_b T² and smaller) is what the closed form leaves out.
      worst_bias = std::max(worst_bias, (closed.bottomRightCorner<3, 3>() -
                                         bias.bottomRightCorner<3, 3>())
                                                .cwiseAbs()
                                                .maxCoeff() /
                                            (q_bias * s.total));
      const Mat7 full = tilt + bias;
      const double neglected = scaled_difference(closed, full);
      worst_neglected = std::max(worst_neglected, neglected);
      // Its scaled size is at most that of Q_eb against √(Q_ee Q_bb): ½ T √(q_b/q_ε) (|R_ij| ≤ 1).
      bound_ratio = std::max(bound_ratio, neglected / (0.5 * s.total * std::sqrt(q_bias / q_tilt)));
    }
  }
  std::printf("process noise: tilt part vs midpoint integral %.2e, bias block %.2e; the "
              "neglected bias coupling %.2e scaled (%.2f of ½T√(q_b/q_ε))\n",
              worst_tilt, worst_bias, worst_neglected, bound_ratio);
  // The midpoint rule on a quadratic integrand with 400 points per sample: relative error
  // ≈ 1/(12·400²) of the curvature term, ≤ 1e-6 (measured ~1e-7).
  EXPECT_LT(worst_tilt, 1e-6);
  EXPECT_LT(worst_bias, 1e-12);  // a constant integrand: exact to rounding
  // The neglected coupling is below its bound and, with the defaults and T ≤ 0.075 s, below
  // 0.01 of the entries' scale (measured ~2e-3): one interval's increment, against a
  // covariance whose tilt and bias variances are ~10⁴ intervals' worth.
  EXPECT_LE(bound_ratio, 1.0 + 1e-6);
  EXPECT_LT(worst_neglected, 0.01);
}

TEST(AttitudeErrorCovariance, ProcessNoiseStopsAtTheCaps) {
  const double g = 9.81, t = 0.02, q = 1e-8, qb = 3e-10;
  ErrorCovariance c;
  c.ee(0, 0) = 2.0;  // one tilt variance at its cap: no tilt noise on either axis
  c.ee(1, 1) = 0.5;
  c.bb.diagonal() << 2.0, 0.5, 1.0;  // at, below, at the bias cap
  const Mat7 before = c.full();
  c.add_process_noise(t, g, q, 2.0, qb, 1.0);
  Mat7 expected = before;
  expected(5, 5) += qb * t;
  EXPECT_EQ((c.full() - expected).cwiseAbs().maxCoeff(), 0.0);
  c.ee(0, 0) = 1.999;
  c.add_process_noise(t, g, q, 2.0, qb, 1.0);
  EXPECT_DOUBLE_EQ(c.ee(0, 0), 1.999 + q * t);
  EXPECT_DOUBLE_EQ(c.ee(1, 1), 0.5 + q * t);
}

// The dense Kalman update of P for H, R (Joseph form) and its gain.
Mat7 dense_update(const Mat7& p, const Eigen::MatrixXd& h, const Eigen::MatrixXd& r,
                  Eigen::MatrixXd* k) {
  const Eigen::MatrixXd s = h * p * h.transpose() + r;
  *k = p * h.transpose() * s.inverse();
  const Mat7 ikh = Mat7::Identity() - *k * h;
  return ikh * p * ikh.transpose() + *k * r * k->transpose();
}

TEST(AttitudeErrorCovariance, ConditioningIsTheDenseKalmanUpdate) {
  std::mt19937_64 rng(33);
  double worst_p = 0.0, worst_k = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Mat7 p = random_covariance(rng);
    const double noise = std::pow(10.0, -4.0 + 3.0 * (trial % 5) / 4.0);  // 1e-4 .. 0.18 (m/s)²
    {
      Eigen::MatrixXd h = Eigen::MatrixXd::Zero(2, 7), k;
      h.leftCols(2).setIdentity();
      const Mat7 expected = dense_update(p, h, noise * Eigen::MatrixXd::Identity(2, 2), &k);
      ErrorCovariance c = blocks_of(p);
      const ErrorCovariance::VelocityGain gain = c.condition_on_velocity(noise);
      worst_p = std::max(worst_p, scaled_difference(c.full(), expected));
      Eigen::Matrix<double, 7, 2> got;
      got << gain.v, gain.e, gain.b_t.transpose();
      worst_k = std::max(worst_k, (got - k).cwiseAbs().maxCoeff() / k.cwiseAbs().maxCoeff());
      const Eigen::Matrix2d s = p.topLeftCorner<2, 2>() + noise * Eigen::Matrix2d::Identity();
      worst_k = std::max(worst_k, (gain.s - s).cwiseAbs().maxCoeff() / s.norm());
      worst_k = std::max(worst_k, (gain.s_inv * s - Eigen::Matrix2d::Identity()).norm());
    }
    {
      const double rb = noise * 1e-5;  // (rad/s)²: against P_bb ~ 1e-6
      Eigen::MatrixXd h = Eigen::MatrixXd::Zero(3, 7), k;
      h.rightCols(3) = -Eigen::Matrix3d::Identity();
      const Mat7 expected = dense_update(p, h, rb * Eigen::MatrixXd::Identity(3, 3), &k);
      ErrorCovariance c = blocks_of(p);
      const Eigen::Matrix<double, 7, 3> gain = c.condition_on_bias(rb);
      worst_p = std::max(worst_p, scaled_difference(c.full(), expected));
      worst_k = std::max(worst_k, (gain - k).cwiseAbs().maxCoeff() / k.cwiseAbs().maxCoeff());
    }
  }
  std::printf("conditioning: P vs dense Joseph %.2e (scaled), gains %.2e (relative)\n", worst_p,
              worst_k);
  // P − K S Kᵀ against the Joseph form: algebraically equal for the optimal gain; the difference
  // is rounding amplified by the posterior's conditioning (≤ 1e3 here), ~1e-13 measured; 1e-10.
  EXPECT_LT(worst_p, 1e-10);
  EXPECT_LT(worst_k, 1e-12);
}

TEST(AttitudeSteadyStateStart, IsTheFixedPointOfTheRiccatiEquation) {
  // A static log: the acquisition ends at rest (1.5 s) and the filter starts at the loop's
  // steady state with the bias prior; its first covariance is read before any correction.
  for (const double tau : {1.0, 4.0, 10.0}) {
    AttitudeFilterParams p;
    p.tau_acc = tau;
    AttitudeFilter f(p);
    const Eigen::Vector3d gyro = Eigen::Vector3d::Zero(), accel(0.0, 0.0, 9.81);
    Mat7 start = Mat7::Zero();
    for (int k = 0; k < 400 && start.isZero(0.0); ++k) {
      f.update(gyro, &accel, 0.005);
      start = f.covariance();
    }
    ASSERT_FALSE(start.isZero(0.0));
    const double q = p.gyro_noise * p.gyro_noise;
    const double r_c = p.gravity * p.gravity * q * std::pow(tau, 4) / 4.0;
    const Eigen::Matrix4d riccati = steady_state_covariance(p.gravity, q, r_c);
    Mat7 expected = Mat7::Zero();
    expected.topLeftCorner<4, 4>() = riccati;
    expected.bottomRightCorner<3, 3>() =
        p.bias_sigma_init * p.bias_sigma_init * Eigen::Matrix3d::Identity();
    const double diff = scaled_difference(start, expected);
    std::printf("tau %.0f s: steady-state start vs Riccati fixed point %.2e (scaled); σ_ε %.3e "
                "rad, σ_v %.3e m/s\n",
                tau, diff, std::sqrt(riccati(2, 2)), std::sqrt(riccati(0, 0)));
    // The closed form against the RK4 fixed point: rounding, ~1e-15 measured; 1e-10 asserted.
    EXPECT_LT(diff, 1e-10);
  }
}

// ---------------------------------------------------------------------------------------------
// ButterworthLowpass

double step_response(double omega, double t) {
  const double s = omega / std::sqrt(2.0);
  return 1.0 - std::exp(-s * t) * (std::cos(s * t) + std::sin(s * t));
}

TEST(AttitudeLowpass, StepResponseIsTheClosedForm) {
  for (const double tau : {0.25, 1.0, 4.0}) {
    const double omega = std::sqrt(2.0) / tau;
    // Irregular steps (1 ms .. 60 ms): the discretisation is exact for every dt, so the samples
    // lie on the continuous step response whatever the spacing.
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> dt_of(0.001, 0.06);
    ButterworthLowpass lp(tau);
    lp.start(Eigen::Vector3d(0.0, 0.0, 0.0));
    lp.hold(Eigen::Vector3d(1.0, -2.0, 0.5));  // three components: three scaled responses
    double t = 0.0, worst = 0.0;
    while (t < 8.0 * tau) {
      const double dt = dt_of(rng);
      lp.step(dt);
      t += dt;
      const double x = step_response(omega, t);
      worst = std::max(worst, (lp.output() - Eigen::Vector3d(x, -2.0 * x, 0.5 * x)).norm());
    }
    std::printf("tau %.2f s: worst |x − x_closed| %.2e over %.1f s\n", tau, worst, t);
    EXPECT_LT(worst, 1e-12);  // rounding only (measured ~1e-15)
  }
}

// The amplitude after the transient, by least squares on sin and cos over whole periods.
double steady_amplitude(double tau, double f, double rate) {
  ButterworthLowpass lp(tau);
  lp.start(Eigen::Vector3d::Zero());
  const double w = 2.0 * M_PI * f, dt = 1.0 / rate;
  const double settle = 30.0 * tau;  // e^(−σt) = e^(−30): the transient is gone
  const double span = std::ceil(4.0 * f * tau) / f + 4.0 / f;  // whole periods
  double ss = 0.0, sc = 0.0, cc = 0.0, ys = 0.0, yc = 0.0;
  const long n = std::lround((settle + span) * rate);
  for (long k = 0; k < n; ++k) {
    const double t0 = k * dt;
    // The input held over [t0, t0 + dt] is its value at the middle of the interval: the hold
    // then delays nothing and only scales by sinc(f/rate) ≈ 1 − 1.6e-6 here.
    lp.hold(Eigen::Vector3d::Constant(std::sin(w * (t0 + 0.5 * dt))));
    lp.step(dt);
    const double t = t0 + dt;
    if (t < settle) continue;
    const double s = std::sin(w * t), c = std::cos(w * t), y = lp.output()(0);
    ss += s * s;
    sc += s * c;
    cc += c * c;
    ys += y * s;
    yc += y * c;
  }
  const double det = ss * cc - sc * sc;
  const double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
  return std::hypot(a, b);
}

TEST(AttitudeLowpass, SteadyStateAmplitudeIsTheButterworthMagnitude) {
  const double tau = 1.0;
  const double fc = std::sqrt(2.0) / tau / (2.0 * M_PI);
  for (const double ratio : {0.2, 0.5, 1.0, 2.0, 4.0}) {
    const double measured = steady_amplitude(tau, ratio * fc, 400.0);
    const double expected = 1.0 / std::sqrt(1.0 + std::pow(ratio, 4));
    std::printf("f/f_c %.1f: amplitude %.6f, 1/√(1 + (f/f_c)⁴) %.6f\n", ratio, measured, expected);
    // The hold's sinc and the fit over a finite span: ≤ 1e-5 measured; 1e-4 relative asserted.
    EXPECT_NEAR(measured / expected, 1.0, 1e-4) << "f/f_c = " << ratio;
  }
}

// u(t): a few slow sinusoids (well inside the pass band and its edge, τ = 1 s).
double input(double t) {
  return std::sin(0.7 * t) + 0.5 * std::sin(1.9 * t + 1.0) + 0.2 * std::sin(4.3 * t + 2.0);
}
constexpr double kMaxRate = 0.7 + 0.5 * 1.9 + 0.2 * 4.3;                         // ≥ max|u'|
constexpr double kMaxCurvature = 0.7 * 0.7 + 0.5 * 1.9 * 1.9 + 0.2 * 4.3 * 4.3;  // ≥ max|u''|

// x(t) of the continuous input by RK4 with 0.1 ms steps, at the given times.
std::vector<double> continuous_response(double tau, const std::vector<double>& times) {
  const double w = std::sqrt(2.0) / tau, h = 1e-4;
  double x = 0.0, v = 0.0, t = 0.0;
  std::vector<double> out;
  auto acc = [&](double tt, double p, double q) {
    return w * w * (input(tt) - p) - std::sqrt(2.0) * w * q;
  };
  for (const double target : times) {
    while (t < target - 1e-12) {
      const double step = std::min(h, target - t);
      const double k1x = v, k1v = acc(t, x, v);
      const double k2x = v + 0.5 * step * k1v, k2v = acc(t + 0.5 * step, x + 0.5 * step * k1x, k2x);
      const double k3x = v + 0.5 * step * k2v, k3v = acc(t + 0.5 * step, x + 0.5 * step * k2x, k3x);
      const double k4x = v + step * k3v, k4v = acc(t + step, x + step * k3x, k4x);
      x += step / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += step / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
      t += step;
    }
    out.push_back(x);
  }
  return out;
}

// The filter over stamps `times` (times[0] = 0), the input held at its value at each interval's
// middle (a sampled signal: its samples stand for the interval they end or start).
std::vector<double> sampled_response(double tau, const std::vector<double>& times) {
  ButterworthLowpass lp(tau);
  lp.start(Eigen::Vector3d::Zero());
  std::vector<double> out{0.0};
  for (std::size_t k = 1; k < times.size(); ++k) {
    lp.hold(Eigen::Vector3d::Constant(input(0.5 * (times[k - 1] + times[k]))));
    lp.step(times[k] - times[k - 1]);
    out.push_back(lp.output()(0));
  }
  return out;
}

TEST(AttitudeLowpass, RegularAndIrregularSamplingGiveTheSameOutput) {
  const double tau = 1.0, duration = 20.0;
  std::vector<double> regular, irregular;
  for (int k = 0; k * 0.01 <= duration; ++k) regular.push_back(k * 0.01);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> dt_of(0.002, 0.05);  // 2-50 ms, mean 26 ms
  for (double t = 0.0; t <= duration; t += dt_of(rng)) irregular.push_back(t);
  const std::vector<double> yr = sampled_response(tau, regular),
                            yi = sampled_response(tau, irregular);
  const std::vector<double> cr = continuous_response(tau, regular),
                            ci = continuous_response(tau, irregular);
  double er = 0.0, ei = 0.0;
  for (std::size_t k = 0; k < yr.size(); ++k) er = std::max(er, std::abs(yr[k] - cr[k]));
  for (std::size_t k = 0; k < yi.size(); ++k) ei = std::max(ei, std::abs(yi[k] - ci[k]));
  // Holding u at its value at the interval's middle, u(t) − u_mid = u'·(t − t_mid) + O(u''dt²/8):
  // the odd first-order part reaches the output only through the slope of the impulse
  // response h over the interval (≤ ∫|h'|·max|u'|·dt²/12 in all), the rest through ∫|h| ≈ 1.04.
  // h(t) = √2ω e^(−σt) sin σt; ∫|h'| by quadrature.
  const double w = std::sqrt(2.0) / tau, sg = w / std::sqrt(2.0);
  double h_slope = 0.0;
  for (double t = 0.0; t < 40.0 * tau; t += 1e-4) {
    h_slope += 1e-4 * std::abs(std::sqrt(2.0) * w * sg * std::exp(-sg * t) *
                               (std::cos(sg * t) - std::sin(sg * t)));
  }
  auto bound = [&](double dt_max) {
    return 1.1 * (kMaxCurvature / 8.0 + h_slope * kMaxRate / 12.0) * dt_max * dt_max;
  };
  std::printf("max |y − y_continuous|: regular %.2e (bound %.2e), irregular %.2e (bound %.2e)\n",
              er, bound(0.01), ei, bound(0.05));
  EXPECT_LT(er, bound(0.01));
  EXPECT_LT(ei, bound(0.05));
}

// ---------------------------------------------------------------------------------------------
// RestDetector

struct PlainRest {
  explicit PlainRest(const RestDetectorParams& p) : p(p) {}
  bool update(const Eigen::Vector3d& g, const Eigen::Vector3d* a, double dt) {
    if (!started) {
      g1 = g2 = g;
      if (a) a1 = a2 = *a;
      has_a = a != nullptr;
      started = true;
      return rest;
    }
    const double alpha = 1.0 - std::exp(-dt / p.filter_time);
    g1 = g1 + alpha * (g - g1);
    g2 = g2 + alpha * (g1 - g2);
    bool still = (g - g2).norm() < p.gyro_threshold;
    for (int i = 0; i < 3; ++i) still = still && std::abs(g2(i)) < p.gyro_max;
    if (a) {
      if (!has_a) {
        a1 = a2 = *a;
        has_a = true;
      }
      a1 = a1 + alpha * (*a - a1);
      a2 = a2 + alpha * (a1 - a2);
      still = still && (*a - a2).norm() < p.accel_threshold;
    }
    still_for = still ? still_for + dt : 0.0;
    rest = still_for >= p.min_duration;
    return rest;
  }
  RestDetectorParams p;
  Eigen::Vector3d g1 = Eigen::Vector3d::Zero(), g2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d a1 = Eigen::Vector3d::Zero(), a2 = Eigen::Vector3d::Zero();
  bool started = false, has_a = false, rest = false;
  double still_for = 0.0;
};

class AttitudeRestDetectorPlain : public ::testing::TestWithParam<double> {};  // jitter

TEST_P(AttitudeRestDetectorPlain, AgreesWithThePlainImplementation) {
  // 6 s still (gyro bias 0.5 °/s, noise), then the walk; missing accelerometer samples.
  const Motion motion(walk_config(20.0), 21, 6.0);
  ImuOptions o;
  o.duration = 20.0;
  o.jitter = GetParam();
  o.bias = Eigen::Vector3d(0.5, -0.3, 0.2) * kDeg;
  std::vector<ImuSample> v = simulate(motion, o);
  RestDetector d;
  PlainRest plain(RestDetectorParams{});
  int rest = 0, flips = 0;
  bool last = false;
  double worst = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const double dt = k == 0 ? 0.0 : v[k].t - v[k - 1].t;
    const Eigen::Vector3d* a = k % 50 == 7 ? nullptr : &v[k].accel;
    const bool r = d.update(v[k].gyro, a, dt);
    ASSERT_EQ(r, plain.update(v[k].gyro, a, dt)) << "t=" << v[k].t;
    ASSERT_EQ(r, d.at_rest());
    worst = std::max(worst, (d.gyro_lowpass() - plain.g2).norm());
    rest += r;
    flips += r != last;
    last = r;
  }
  std::printf("jitter %.1f: %d samples at rest, %d changes, worst |Δω_lp| %.2e rad/s\n", GetParam(),
              rest, flips, worst);
  EXPECT_GT(rest, 400);  // the static part (6 − 1.5 s at ≈ 100 Hz) and the walk's pauses, if any
  EXPECT_GE(flips, 1);
  EXPECT_LT(worst, 1e-12);  // expm1 vs 1 − exp and a cached α: rounding
}

INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeRestDetectorPlain, ::testing::Values(0.0, 0.3));

TEST(AttitudeRestDetector, RestIsDeclaredExactlyAfterMinDuration) {
  // dt = 1/128 s (exact in binary, so the accumulated still time is exact): min_duration 1.5 s is
  // 192 intervals after the first sample.
  RestDetectorParams p;
  RestDetector d(p);
  const double dt = 1.0 / 128.0;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 1e-3);
  const Eigen::Vector3d bias(0.01, -0.005, 0.0), g(0.0, 0.0, 9.81);
  for (int k = 0; k <= 400; ++k) {
    const Eigen::Vector3d gyro = bias + Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Vector3d accel = g + 10.0 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const bool r = d.update(gyro, &accel, k == 0 ? 0.0 : dt);
    ASSERT_EQ(r, k >= 192) << "k=" << k << " (t = " << k * dt << " s)";
  }
  // A slow steady turn (3 °/s > gyro_max 2 °/s) is never rest; 1 °/s is, after 1.5 s.
  for (const double rate_deg : {3.0, 1.0}) {
    RestDetector turn(p);
    bool any = false;
    int first = -1;
    for (int k = 0; k <= 1000; ++k) {
      const Eigen::Vector3d gyro(0.0, 0.0, rate_deg * kDeg);
      if (turn.update(gyro, &g, k == 0 ? 0.0 : dt) && first < 0) first = k;
      any = any || turn.at_rest();
    }
    if (rate_deg > 2.0) {
      EXPECT_FALSE(any);
    } else {
      EXPECT_EQ(first, 192);
    }
  }
}

}  // namespace
}  // namespace fusegraph::attitude_test
