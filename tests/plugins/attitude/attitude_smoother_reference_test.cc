// AttitudeSmoother against a second implementation of (S1)-(S5) written the long way (below):
// the forward and backward passes with ReferenceFilter, the bias fusion as a covariance-weighted
// mean, the strapdown frame through AngleAxisd, the zero-phase low-pass by RK4 with ≤ 1 ms
// sub-steps instead of the exact discretisation, the inclination as an axis-angle and the output
// at the stamp (S5) through AngleAxisd; on the log
// of attitude_reference_log.hpp under its five parameter sets.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_reference.hpp"
#include "attitude_reference_log.hpp"
#include "attitude_sim.hpp"
#include "attitude_smoother.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilterParams;
using attitude::AttitudeSmoother;

struct ReferenceEstimate {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias = Eigen::Vector3d::Zero(), lowpassed = Eigen::Vector3d::Zero();
  bool valid = false;
  // The pass is in its first acquisition: it has an attitude but has learnt nothing (P_b = 0).
  bool forward_acquiring = false, backward_acquiring = false;
};

int interval_steps(double dt, double nominal) {
  return nominal > 0.0 && dt > 1.5 * nominal
             ? static_cast<int>(std::min(32.0, std::round(dt / nominal)))
             : 1;
}

// ẍ + √2 ω ẋ + ω² x = ω² u with u held, over dt, by RK4 with sub-steps of ≤ 1 ms.
void butterworth_rk4(double omega, const Eigen::Vector3d& u, double dt, Eigen::Vector3d* x,
                     Eigen::Vector3d* xd) {
  const int n = std::max(8, static_cast<int>(std::ceil(dt / 1e-3)));
  const double h = dt / n, w2 = omega * omega, c = std::sqrt(2.0) * omega;
  auto acc = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& v) -> Eigen::Vector3d {
    return w2 * (u - p) - c * v;
  };
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p0 = *x, v0 = *xd;
    // k1 of the position is the velocity v0 itself.
    const Eigen::Vector3d k1v = acc(p0, v0);
    const Eigen::Vector3d k2p = v0 + 0.5 * h * k1v, k2v = acc(p0 + 0.5 * h * v0, k2p);
    const Eigen::Vector3d k3p = v0 + 0.5 * h * k2v, k3v = acc(p0 + 0.5 * h * k2p, k3p);
    const Eigen::Vector3d k4p = v0 + h * k3v, k4v = acc(p0 + h * k3p, k4p);
    *x = p0 + h / 6.0 * (v0 + 2.0 * k2p + 2.0 * k3p + k4p);
    *xd = v0 + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
}

std::vector<ReferenceEstimate> reference_smooth(const std::vector<AttitudeSmoother::Sample>& s,
                                                const AttitudeFilterParams& p) {
  const std::size_t n = s.size();
  std::vector<ReferenceEstimate> out(n);
  std::vector<double> dts;
  for (std::size_t k = 1; k < n; ++k) dts.push_back(s[k].t - s[k - 1].t);
  std::sort(dts.begin(), dts.end());
  const double median = dts[dts.size() / 2];

  // S1: a forward and a backward (rates negated) filter, fused by their covariances.
  // A filter before the end of its first acquisition has learnt nothing (its P_b is zero then,
  // which is no certainty): the other one's estimate stands alone.
  std::vector<Eigen::Matrix3d> pf(n);
  std::vector<bool> forward_started(n);
  ReferenceFilter forward(p);
  for (std::size_t k = 0; k < n; ++k) {
    forward.update(s[k].gyro, s[k].has_accel ? &s[k].accel : nullptr,
                   k == 0 ? 0.0 : s[k].t - s[k - 1].t, s[k].quasi_static, median);
    out[k].bias = forward.gyro_bias();
    pf[k] = forward.bias_covariance();
    forward_started[k] = forward.acquired();
    out[k].forward_acquiring = forward.initialized() && !forward.acquired();
  }
  AttitudeFilterParams reversed = p;
  reversed.initial_bias = -p.initial_bias;
  ReferenceFilter backward(reversed);
  for (std::size_t k = n; k-- > 0;) {
    const Eigen::Vector3d* a = s[k].has_accel ? &s[k].accel : nullptr;
    if (k + 1 == n) {
      backward.update(-s[k].gyro, a, 0.0, s[k].quasi_static, 0.0);
    } else {
      const double dt = s[k + 1].t - s[k].t;
      const int steps = dt <= p.max_gap ? interval_steps(dt, median) : 1;
      for (int j = steps; j >= 1; --j) {
        const double f = static_cast<double>(j) / steps;
        const Eigen::Vector3d w = (1.0 - f) * s[k].gyro + f * s[k + 1].gyro;
        backward.update(-w, j == 1 ? a : nullptr, dt / steps, j == 1 && s[k].quasi_static, 0.0);
      }
    }
    out[k].backward_acquiring = backward.initialized() && !backward.acquired();
    if (!p.estimate_bias) {
      out[k].bias = p.initial_bias;
      continue;
    }
    if (!backward.acquired()) continue;
    if (!forward_started[k]) {
      out[k].bias = -backward.gyro_bias();
      continue;
    }
    // The covariance-weighted mean P_b S⁻¹ b_f + P_f S⁻¹ b_b, S = P_f + P_b (the README's gain
    // form rearranged).
    const Eigen::Matrix3d pb = backward.bias_covariance();
    const Eigen::Matrix3d sum = pf[k] + pb;
    if (sum.diagonal().minCoeff() > 0.0) {
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(sum);
      const Eigen::Vector3d bf = out[k].bias, bb = -backward.gyro_bias();
      out[k].bias = pb * ldlt.solve(bf) + pf[k] * ldlt.solve(bb);
    }
  }

  // S2-S4 per segment (no dt above max_gap inside).
  const double omega = std::sqrt(2.0) / p.tau_acc;
  std::size_t begin = 0;
  for (std::size_t end = 1; end <= n; ++end) {
    if (end < n && s[end].t - s[end - 1].t <= p.max_gap) continue;
    // S2: the gyro frame
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    std::vector<Eigen::Quaterniond> qg(end - begin);
    std::vector<Eigen::Vector3d> force(end - begin);
    for (std::size_t k = begin; k < end; ++k) {
      if (k > begin) {
        const double dt = s[k].t - s[k - 1].t;
        const int steps = interval_steps(dt, median);
        for (int j = 1; j <= steps; ++j) {
          const double f = static_cast<double>(j) / steps;
          const Eigen::Vector3d w =
              (1.0 - f) * (s[k - 1].gyro - out[k - 1].bias) + f * (s[k].gyro - out[k].bias);
          q = q * exp_rotation(w * (dt / steps));
        }
        q.normalize();
      }
      qg[k - begin] = q;
    }
    // The specific force in that frame, a missing sample holding the previous (the first
    // available one before any).
    std::size_t first = begin;
    while (first < end && !s[first].has_accel) ++first;
    if (first == end) {
      begin = end;
      continue;
    }
    // Each force rotated back to the gyro's instant with (I − d·[ω − b̂_s]×), as in the filter.
    auto force_at = [&](std::size_t k) -> Eigen::Vector3d {
      const Eigen::Matrix3d undelay =
          Eigen::Matrix3d::Identity() - p.accel_delay * skew(s[k].gyro - out[k].bias);
      return qg[k - begin] * (undelay * s[k].accel);
    };
    Eigen::Vector3d held = force_at(first);
    for (std::size_t k = begin; k < end; ++k) {
      if (s[k].has_accel) held = force_at(k);
      force[k - begin] = held;
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int count = 0;
    for (std::size_t k = begin; k < end && s[k].t - s[begin].t <= p.tau_acc; ++k, ++count) {
      mean += force[k - begin];
    }
    mean /= count;
    // S3: forward from rest at the mean, backward from rest at the last forward output.
    std::vector<Eigen::Vector3d> yf(end - begin), yb(end - begin);
    Eigen::Vector3d x = mean, xd = Eigen::Vector3d::Zero();
    yf[0] = x;
    for (std::size_t k = begin + 1; k < end; ++k) {
      butterworth_rk4(omega, force[k - 1 - begin], s[k].t - s[k - 1].t, &x, &xd);
      yf[k - begin] = x;
    }
    x = yf[end - 1 - begin];
    xd.setZero();
    yb[end - 1 - begin] = x;
    for (std::size_t k = end - 1; k-- > begin;) {
      butterworth_rk4(omega, yf[k + 1 - begin], s[k + 1].t - s[k].t, &x, &xd);
      yb[k - begin] = x;
    }
    // S4: the inclination of the smoothed gravity direction
    for (std::size_t k = begin; k < end; ++k) {
      out[k].lowpassed = yb[k - begin];
      const Eigen::Vector3d up = yb[k - begin].normalized();
      out[k].q = (rotation_onto_up(up) * qg[k - begin]).normalized();
      // S5: the orientation at the stamp, the rate held over the sensor latency
      const Eigen::Vector3d turn = (s[k].gyro - out[k].bias) * p.gyro_latency;
      if (turn.norm() > 0.0) {
        out[k].q =
            (out[k].q * Eigen::Quaterniond(Eigen::AngleAxisd(turn.norm(), turn.normalized())))
                .normalized();
      }
      out[k].valid = out[k].q.coeffs().allFinite();
    }
    begin = end;
  }
  return out;
}

// The log as the smoother's samples.
std::vector<AttitudeSmoother::Sample> smoother_samples(const std::vector<ImuSample>& data) {
  std::vector<AttitudeSmoother::Sample> samples;
  for (const ImuSample& d : data) {
    AttitudeSmoother::Sample s;
    s.t = d.t;
    s.gyro = d.gyro;
    s.accel = d.accel;
    s.has_accel = d.has_accel;
    s.quasi_static = d.quasi_static;
    samples.push_back(s);
  }
  return samples;
}

// The smoother and reference_smooth() over the same reference log (12 s).
struct SmoothedReferenceLog {
  explicit SmoothedReferenceLog(const AttitudeFilterParams& p)
      : data(reference_log(12)), samples(smoother_samples(data)), smoother(p) {
    for (const AttitudeSmoother::Sample& s : samples) smoother.add(s);
    smoother.smooth();
    ref = reference_smooth(samples, p);
  }
  std::vector<ImuSample> data;
  std::vector<AttitudeSmoother::Sample> samples;
  AttitudeSmoother smoother;
  std::vector<ReferenceEstimate> ref;
};

class AttitudeSmootherReference : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(AttitudeSmootherReference, AgreesWithTheLongWay) {
  const SmoothedReferenceLog run(GetParam().params);
  const auto& [data, samples, smoother, ref] = run;
  double worst_q = 0.0, worst_b = 0.0, worst_f = 0.0, worst_truth = 0.0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const auto& e = smoother.estimate(k);
    ASSERT_EQ(e.valid, ref[k].valid) << k;
    if (!e.valid) continue;
    worst_q = std::max(worst_q, angle_between(e.orientation, ref[k].q));
    worst_b = std::max(worst_b, (e.gyro_bias - ref[k].bias).cwiseAbs().maxCoeff());
    worst_f = std::max(worst_f, (e.lowpassed - ref[k].lowpassed).norm() / ref[k].lowpassed.norm());
    worst_truth = std::max(worst_truth, inclination_error(e.orientation, data[k].truth));
  }
  std::printf(
      "[%s] %zu samples; worst |Δq| %.2e rad, |Δb| %.2e rad/s, |Δf|/|f| %.2e; "
      "worst inclination error %.3f°\n",
      GetParam().name, samples.size(), worst_q, worst_b, worst_f, worst_truth / kDeg);
  // RK4 with ≤ 1 ms sub-steps against the exact discretisation, a covariance-weighted mean
  // against the gain form: rounding and RK4's O((ωh)⁴) error, ~1e-14 measured; 1e-9 asserted.
  EXPECT_LT(worst_q, 1e-9);
  EXPECT_LT(worst_b, 1e-9);
  EXPECT_LT(worst_f, 1e-9);
  // The estimate is not only consistent but useful: the truth is within a few degrees.
  EXPECT_LT(worst_truth, 5.0 * kDeg);
  // At the first and the last sample (no accelerometer there: one pass has not started) the
  // bias is the other pass's, close to the truth: ≤ 7.5e-4 rad/s measured (the other pass has
  // crossed the bridged 0.5 s hole, which disturbs its bias), 2e-3 asserted. It was
  // initial_bias = 0, 6e-3 rad/s off, when a pass that had not started was fused as if certain.
  if (std::string(GetParam().name) == "defaults") {
    const Eigen::Vector3d truth(0.004, -0.006, 0.003);
    for (const std::size_t k : {std::size_t{0}, samples.size() - 1}) {
      const double err = (smoother.estimate(k).gyro_bias - truth).cwiseAbs().maxCoeff();
      std::printf("smoothed bias error at sample %zu: %.2e rad/s\n", k, err);
      EXPECT_LT(err, 2e-3) << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeSmootherReference,
                         ::testing::ValuesIn(reference_cases()),
                         [](const auto& info) { return std::string(info.param.name); });

// The smoothed bias against the simulated truth (a constant bias), on the samples where both
// passes have learnt something, and on those where a pass is in its first acquisition (it has an
// attitude, P_b = 0 and b̂ = initial_bias: it has learnt nothing yet, and the other pass's
// estimate must stand alone).
struct BiasErrors {
  double settled = 0.0, acquiring = 0.0;                          // max |b̂_s − b|_∞, rad/s
  double inclination_settled = 0.0, inclination_acquiring = 0.0;  // max inclination error, rad
  int acquiring_samples = 0;
};

BiasErrors smoothed_bias_errors() {
  const SmoothedReferenceLog run{AttitudeFilterParams{}};
  const auto& [data, samples, smoother, ref] = run;
  const Eigen::Vector3d truth(0.004, -0.006, 0.003);
  BiasErrors e;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const double err = (smoother.estimate(k).gyro_bias - truth).cwiseAbs().maxCoeff();
    const double incl = inclination_error(smoother.estimate(k).orientation, data[k].truth);
    if (ref[k].forward_acquiring || ref[k].backward_acquiring) {
      e.acquiring = std::max(e.acquiring, err);
      e.inclination_acquiring = std::max(e.inclination_acquiring, incl);
      ++e.acquiring_samples;
    } else {
      e.settled = std::max(e.settled, err);
      e.inclination_settled = std::max(e.inclination_settled, incl);
    }
  }
  std::printf(
      "smoothed bias error: max %.2e rad/s on the %d samples where a pass is in its first "
      "acquisition, %.2e on the others; inclination error max %.3f° / %.3f°\n",
      e.acquiring, e.acquiring_samples, e.settled, e.inclination_acquiring / kDeg,
      e.inclination_settled / kDeg);
  return e;
}

TEST(AttitudeSmootherBias, IsNearTheTruthWhereBothPassesHaveLearnt) {
  const BiasErrors e = smoothed_bias_errors();
  EXPECT_GT(e.acquiring_samples, 300);  // ≈ 1.5 s at the start, 3 s at the end, at 100 Hz
  // The bound of the end samples above: measured 1.1e-3 rad/s (the passes cross the 0.5 s hole
  // and the 27 s gap), 2e-3 asserted, a third of the true |b_y|.
  EXPECT_LT(e.settled, 2e-3);
}

// (Until 703bd33 such a pass was fused as if certain: the smoothed bias was initial_bias there,
// 6.0e-3 rad/s off on the 455 samples of the first 1.5 s and the last 3 s of this log.)
TEST(AttitudeSmootherBias, IsNearTheTruthWhileAPassIsInItsFirstAcquisition) {
  const BiasErrors e = smoothed_bias_errors();
  EXPECT_GT(e.acquiring_samples, 300);
  EXPECT_LT(e.acquiring, 2e-3);
}

}  // namespace
}  // namespace fusegraph::attitude_test
