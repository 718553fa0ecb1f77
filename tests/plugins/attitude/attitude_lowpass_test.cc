// ButterworthLowpass (lowpass.hpp) against the closed-form step response of
// ẍ + √2ωẋ + ω²x = ω²u, x(t) = 1 − e^(−σt)(cos νt + sin νt) with σ = ν = ω/√2; against the
// magnitude response 1/√(1 + (f/f_c)⁴), f_c = ω/2π, in steady state; and, sampled regularly and
// irregularly, against the continuous-time response to the same input (RK4).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "lowpass.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::ButterworthLowpass;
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
  const double w = 2.0 * std::numbers::pi * f, dt = 1.0 / rate;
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
  const double fc = std::sqrt(2.0) / tau / (2.0 * std::numbers::pi);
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

}  // namespace
}  // namespace fusegraph::attitude_test
