// AttitudeFilter and AttitudeSmoother against second implementations written the long way
// (attitude_reference.hpp for the filter; below for the smoother's S1-S4), fed the same inputs:
// a simulated walk that starts with a rest (the acquisition ends early at rest; rest detection,
// ZUPT and rest-bias updates run), with jittered stamps (correction intervals of 2 or 3 samples),
// a stretch of random drop-outs and one of consecutive drop-outs (the rate and force
// interpolation run), missing accelerometer samples (propagation only), a 0.5 s hole whose first
// sample after it has no accelerometer (the acquisition restarts without a force: re-acquired
// with the default max_gap_s 0.25, bridged with the 32-step cap where max_gap_s is 1), a long
// gap in the middle of the walk that ends at a moving sample (an acquisition in motion), and the
// truth's quasi-static label as the qri evidence (quasi-static samples preferred).
//
// The plugin's hot path (ErrorCovariance's block-wise F P Fᵀ of the accumulated transition and
// its closed-form process noise, P − K S Kᵀ with a symmetrised result, the closed-form steady
// state, the series quaternion exponential, FromTwoVectors of a running correction, the exact
// Butterworth discretisation) must agree with them to rounding over a few thousand samples.
#include "attitude_reference.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_sim.hpp"
#include "attitude_smoother.hpp"
#include "fusegraph/math/sample_clock.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilter;
using attitude::AttitudeFilterParams;
using attitude::AttitudeSmoother;
using attitude::SampleUse;

// 40 s at 100 Hz (≈ 3500 samples after the drops and the gaps): 4 s of rest, then the walk.
std::vector<ImuSample> reference_log(std::uint64_t seed) {
  const Motion motion(walk_config(40.0), seed, 4.0);
  ImuOptions o;
  o.duration = 40.0;
  o.jitter = 0.1;
  o.drop = 0.3;
  o.drop_from = 12.0;
  o.drop_to = 18.0;
  o.bias = Eigen::Vector3d(0.004, -0.006, 0.003);
  o.seed = seed;
  std::vector<ImuSample> v = simulate(motion, o);
  v = with_gap(v, 20.0, 20.12);  // ≈ 11 consecutive samples: a 12-step interpolation
  v = with_gap(v, 23.0, 23.5);   // ≈ 49: above max_gap 0.25 s; with max_gap 1 s the 32-step cap
  for (ImuSample& s : v) {
    if (s.t >= 23.5) {  // the first sample after the hole: no accelerometer
      s.has_accel = false;
      break;
    }
  }
  // A gap longer than max_gap that ends at a moving sample (dynamic phase, | ‖a‖ − g | > 1 m/s²).
  double gap_end = 28.4;
  for (const ImuSample& s : v) {
    if (s.t > gap_end && !s.quasi_static && std::abs(s.accel.norm() - 9.81) > 1.0) {
      gap_end = s.t;
      break;
    }
  }
  v = with_gap(v, 27.0, gap_end - 1e-9);
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k % 97 == 50) v[k].has_accel = false;  // ≈ 1 % of the samples: propagation only
  }
  // The first and the last two samples without accelerometer: the filter starts at the second,
  // and the smoother's backward pass at the third from the end.
  v[0].has_accel = v[v.size() - 1].has_accel = v[v.size() - 2].has_accel = false;
  return v;
}

struct ReferenceCase {
  const char* name;
  AttitudeFilterParams params;
};

std::vector<ReferenceCase> reference_cases() {
  std::vector<ReferenceCase> cases;
  cases.push_back({"defaults", {}});
  AttitudeFilterParams fixed;
  fixed.estimate_bias = false;
  fixed.initial_bias = Eigen::Vector3d(0.004, -0.006, 0.003);
  cases.push_back({"fixed_bias", fixed});
  AttitudeFilterParams fast;
  fast.tau_acc = 1.0;
  fast.rest_updates = false;
  fast.bias_max = 0.005;         // below the true |b_y|: the clip is active
  fast.tilt_sigma_max = 1.2e-4;  // about the steady-state tilt σ for τ = 1 s: the cap gates
  fast.acquire = 1.0;
  cases.push_back({"fast_no_rest_clipped_capped", fast});
  AttitudeFilterParams every;
  every.correction_interval = 0.0;  // one propagation and correction per sample
  every.accel_delay = 0.0;
  cases.push_back({"every_sample_no_delay", every});
  AttitudeFilterParams bridged;
  bridged.correction_interval = 0.1;  // ≈ 10 samples per interval
  bridged.max_gap = 1.0;              // the 0.5 s hole bridged, with the 32-step cap
  bridged.accel_delay = -0.004;
  bridged.quasi_static_min = 0.2;
  cases.push_back({"long_interval_bridged", bridged});
  return cases;
}

class AttitudeFilterReference : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(AttitudeFilterReference, AgreesWithTheLongWayToRounding) {
  const AttitudeFilterParams p = GetParam().params;
  const std::vector<ImuSample> data = reference_log(11);
  AttitudeFilter filter(p);
  ReferenceFilter reference(p);
  SampleClock clock(p.max_gap);
  double worst_q = 0.0, worst_b = 0.0, worst_p = 0.0, worst_nis = 0.0, worst_v = 0.0;
  int updated = 0, propagated = 0, reacquired = 0, rest = 0, interpolated = 0, corrected = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const ImuSample& s = data[k];
    ASSERT_TRUE(SampleClock::accepted(clock.tick(s.t)));
    const double dt = clock.dt(), nominal = clock.median_dt();
    const bool evidence = s.quasi_static;
    const Eigen::Vector3d* a = s.has_accel ? &s.accel : nullptr;
    const SampleUse use = filter.update(s.gyro, a, dt, evidence, nominal);
    const SampleUse ref_use = reference.update(s.gyro, a, dt, evidence, nominal);
    ASSERT_EQ(static_cast<int>(use), static_cast<int>(ref_use)) << "k=" << k << " t=" << s.t;
    ASSERT_EQ(filter.initialized(), reference.initialized());
    ASSERT_EQ(filter.at_rest(), reference.at_rest()) << "t=" << s.t;
    ASSERT_EQ(filter.corrected(), reference.corrected()) << "t=" << s.t;
    updated += use == SampleUse::kUpdated;
    propagated += use == SampleUse::kPropagated;
    reacquired += use == SampleUse::kReacquired;
    rest += filter.at_rest();
    corrected += filter.corrected() && use != SampleUse::kReacquired;
    interpolated += nominal > 0.0 && dt > 1.5 * nominal && dt <= p.max_gap;
    if (!filter.initialized()) continue;
    worst_q = std::max(worst_q, angle_between(filter.orientation(), reference.orientation()));
    worst_b = std::max(worst_b, (filter.gyro_bias() - reference.gyro_bias()).cwiseAbs().maxCoeff());
    // Each covariance entry relative to its own scale √(P_ii P_jj).
    const Mat7 pf = filter.covariance();
    const Mat7& pr = reference.covariance();
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        const double scale = std::sqrt(pr(i, i) * pr(j, j));
        if (scale == 0.0) {
          ASSERT_EQ(pf(i, j), 0.0) << i << "," << j << " t=" << s.t;
        } else {
          worst_p = std::max(worst_p, std::abs(pf(i, j) - pr(i, j)) / scale);
        }
      }
    }
    // The last correction's innovation (v̂ before it), S and NIS, held between corrections.
    const double sv = std::sqrt(reference.innovation_covariance().trace());
    if (sv > 0.0) {
      worst_v = std::max(worst_v, (filter.innovation() - reference.innovation()).norm() / sv);
      worst_v =
          std::max(worst_v, (filter.innovation_covariance() - reference.innovation_covariance())
                                    .cwiseAbs()
                                    .maxCoeff() /
                                (sv * sv));
    }
    worst_nis = std::max(worst_nis,
                         std::abs(filter.nis() - reference.nis()) / std::max(1.0, reference.nis()));
  }
  std::printf(
      "[%s] %zu samples: %d updated, %d propagated, %d reacquired, %d at rest, %d interpolated, "
      "%d corrected (%d of several samples), tilt noise capped %d; acquisitions at rest %d, in "
      "motion %d, from quasi-static samples %d, restarted without a force %d; worst |Δq| %.2e "
      "rad, |Δb| %.2e rad/s, ΔP/scale %.2e, Δ(v̂, S)/scale %.2e, ΔNIS %.2e\n",
      GetParam().name, data.size(), updated, propagated, reacquired, rest, interpolated, corrected,
      reference.multi_sample_corrections, reference.capped_tilt_noise,
      reference.acquisitions_at_rest, reference.acquisitions_in_motion,
      reference.acquisitions_still_mean, reference.restarts_without_accel, worst_q, worst_b,
      worst_p, worst_v, worst_nis);
  // Every path of update() ran.
  EXPECT_GT(updated, 3000);
  EXPECT_GT(propagated, 20);
  EXPECT_GT(interpolated, 100);
  EXPECT_EQ(corrected, reference.corrections);
  EXPECT_GT(reference.multi_sample_corrections, p.correction_interval > 0.0 ? 1000 : -1);
  if (p.correction_interval == 0.0) {
    EXPECT_EQ(reference.multi_sample_corrections, 0);
  }
  EXPECT_GE(reference.acquisitions_in_motion, 1);  // after the 27 s gap (and the 23.5 s one)
  if (p.rest_updates) {
    EXPECT_GT(rest, 150);
  }
  EXPECT_GE(reference.acquisitions_at_rest, 1);  // the start at rest (the detector still runs)
  EXPECT_GE(reference.acquisitions_still_mean, 1);
  if (p.max_gap < 0.5) {
    EXPECT_EQ(reacquired, 2);  // the start and the 27 s gap; the 23.5 s one restarts without
    EXPECT_EQ(reference.restarts_without_accel, 1);  // a force, and begins at its next sample
  } else {
    EXPECT_EQ(reacquired, 2);
    EXPECT_EQ(reference.restarts_without_accel, 0);
  }
  if (std::string(GetParam().name).find("capped") != std::string::npos) {
    EXPECT_GT(reference.capped_tilt_noise, 0);
    EXPECT_LT(reference.capped_tilt_noise, reference.corrections);
  }
  // The two differ only in the order of rounding: ~1e-13 measured, 1e-9 asserted.
  EXPECT_LT(worst_q, 1e-9);
  EXPECT_LT(worst_b, 1e-9);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_v, 1e-9);
  EXPECT_LT(worst_nis, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeFilterReference, ::testing::ValuesIn(reference_cases()),
                         [](const auto& info) { return std::string(info.param.name); });

// ---------------------------------------------------------------------------------------------
// AttitudeSmoother (S1-S4) the long way.

struct ReferenceEstimate {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias = Eigen::Vector3d::Zero(), lowpassed = Eigen::Vector3d::Zero();
  bool valid = false;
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
    const Eigen::Vector3d k1p = v0, k1v = acc(p0, v0);
    const Eigen::Vector3d k2p = v0 + 0.5 * h * k1v, k2v = acc(p0 + 0.5 * h * k1p, k2p);
    const Eigen::Vector3d k3p = v0 + 0.5 * h * k2v, k3v = acc(p0 + 0.5 * h * k2p, k3p);
    const Eigen::Vector3d k4p = v0 + h * k3v, k4v = acc(p0 + h * k3p, k4p);
    *x = p0 + h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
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

  // S1: a forward and a backward (rates negated) filter, fused in information form.
  // A filter that has no attitude yet has learnt nothing: the other one's estimate stands alone.
  std::vector<Eigen::Matrix3d> pf(n);
  std::vector<bool> forward_started(n);
  ReferenceFilter forward(p);
  for (std::size_t k = 0; k < n; ++k) {
    forward.update(s[k].gyro, s[k].has_accel ? &s[k].accel : nullptr,
                   k == 0 ? 0.0 : s[k].t - s[k - 1].t, s[k].quasi_static, median);
    out[k].bias = forward.gyro_bias();
    pf[k] = forward.bias_covariance();
    forward_started[k] = forward.initialized();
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
    if (!p.estimate_bias) {
      out[k].bias = p.initial_bias;
      continue;
    }
    if (!backward.initialized()) continue;
    if (!forward_started[k]) {
      out[k].bias = -backward.gyro_bias();
      continue;
    }
    const Eigen::Matrix3d pb = backward.bias_covariance();
    const Eigen::Matrix3d if_ = pf[k].inverse(), ib = pb.inverse();
    out[k].bias = (if_ + ib).ldlt().solve(if_ * out[k].bias + ib * -backward.gyro_bias());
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
      out[k].valid = out[k].q.coeffs().allFinite();
    }
    begin = end;
  }
  return out;
}

class AttitudeSmootherReference : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(AttitudeSmootherReference, AgreesWithTheLongWay) {
  const AttitudeFilterParams p = GetParam().params;
  const std::vector<ImuSample> data = reference_log(12);
  std::vector<AttitudeSmoother::Sample> samples;
  AttitudeSmoother smoother(p);
  for (const ImuSample& d : data) {
    AttitudeSmoother::Sample s;
    s.t = d.t;
    s.gyro = d.gyro;
    s.accel = d.accel;
    s.has_accel = d.has_accel;
    s.quasi_static = d.quasi_static;
    samples.push_back(s);
    smoother.add(s);
  }
  smoother.smooth();
  const std::vector<ReferenceEstimate> ref = reference_smooth(samples, p);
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
  // RK4 with ≤ 1 ms sub-steps against the exact discretisation, an information-form fusion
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

}  // namespace
}  // namespace fusegraph::attitude_test
