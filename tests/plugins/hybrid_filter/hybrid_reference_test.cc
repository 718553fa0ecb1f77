// The hybrid estimator against a second implementation of ALGORITHM §5.4–§5.6 written the plain
// way: libm trigonometry, Euler angles through rotation::matrix_to_euler, the generic Joseph-form
// KalmanWorkspace for both updates, and q rebuilt from the corrected Euler angles instead of
// rotated by a correction quaternion. The estimator's hot path (fast_math, the innovation taken
// from the accelerometer and q without forming the predicted angles, closed-form 2×2 algebra) must
// agree with it to rounding on a long gait run, in every mode the bench times, on regular stamps
// and on jittered stamps with 30 % of the samples dropped. The time handling is re-implemented
// plainly too: dt = the stamp difference, T̄ = the median of the last 31 regular dts (rounded to
// 28 significant bits by frexp), the window fits over −i·T̄ when every dt in the window is T̄ to
// 1e-6 and over the true stamps otherwise (ALGORITHM §5.4–§5.6 with the seed's T = dt, T² = dt·T̄).
#include "hybrid_reference.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fusegraph/math/rotation.hpp"
#include "gravity_monitor.hpp"
#include "hybrid_orientation_estimator.hpp"
#include "hybrid_sim.hpp"

namespace fusegraph::hybrid {
namespace {

namespace rot = fusegraph::rotation;
using reference_test::PlainClock;
using reference_test::ReferenceHybrid;
using reference_test::ReferenceOutput;

struct Case {
  const char* name;
  HybridMode mode;
  DriftState state;
  bool window;  // an external window drives F2
  DriftMeasurement measurement;
  Propagation propagation = Propagation::kExact;
  bool irregular = false;  // stamps jittered ±20 % and 30 % of the samples dropped
};

// The gait every case runs on: 40 s, 8000 samples, ~130 QRI runs.
test::GaitScenario reference_gait() {
  test::GaitScenario s;
  s.duration = 40.0;
  s.sway_roll = 0.35;  // large enough that E, J and the yaw coupling matter
  s.sway_pitch = 0.25;
  return s;
}

// The estimator's configuration of a case on the gait `s`, the external window on.
HybridConfig reference_config(const Case& k, const test::GaitScenario& s) {
  HybridConfig c;
  c.mode = k.mode;
  c.internal_window = false;
  c.drift_measurement = k.measurement;
  c.angle.propagation = k.propagation;
  c.drift.state = k.state;
  c.drift.q_d = s.drift_q;
  c.drift.p_max = 1e-3;
  c.angle.sigma_accel = Eigen::Matrix3d::Identity() * s.sigma_accel * s.sigma_accel;
  c.angle.sigma_gyro = Eigen::Matrix3d::Identity() * s.sigma_gyro * s.sigma_gyro;
  c.angle.sigma_gyro(2, 2) *= 4.0;  // not isotropic: E Σ_ω Eᵀ has off-diagonal terms
  c.angle.gravity = s.gravity;
  return c;
}

// How far the estimator and the reference came apart over a run, and how much of them it used.
struct Disagreement {
  int updates = 0, drift_updates = 0, irregular_windows = 0;
  double worst_q = 0.0, worst_p = 0.0, worst_nis = 0.0, worst_drift = 0.0;

  void add(const HybridOutput& o, const ReferenceOutput& r, bool irregular_dt) {
    irregular_windows += r.gamma_d && irregular_dt;
    const Eigen::Vector4d rq = rot::to_wxyz<double>(r.q);
    worst_q = std::max(worst_q, (o.quaternion - rq).cwiseAbs().maxCoeff());
    worst_p = std::max(worst_p, (o.p_theta - r.p_theta).cwiseAbs().maxCoeff() / r.p_theta.norm());
    worst_drift = std::max({worst_drift, (o.drift - r.drift).cwiseAbs().maxCoeff(),
                            (o.p_drift - r.p_drift).cwiseAbs().maxCoeff()});
    if (r.gamma_theta) {
      worst_nis = std::max(worst_nis, std::abs(o.nis - r.nis) / std::max(1.0, r.nis));
      ++updates;
    }
    drift_updates += r.gamma_d;
  }
};

// The estimator and the reference side by side on the gait of `s`, F1 in front of both; the
// switches, dt and Euler angles must agree at every sample.
void run_side_by_side(const Case& k, const test::GaitScenario& s, Disagreement* result) {
  const std::vector<test::GaitSample> gait = test::generate_gait(s);
  const HybridConfig c = reference_config(k, s);
  const Eigen::Vector3d euler0(0.1, -0.2, 0.3), bias0(0.01, -0.02, 0.005);
  HybridOrientationEstimator est(c);
  est.initialize(euler0, k.mode == HybridMode::kStandard ? Eigen::Vector3d::Zero() : bias0);
  ReferenceHybrid ref(c, euler0, k.mode == HybridMode::kStandard ? Eigen::Vector3d::Zero() : bias0);

  GravityMonitorConfig mc = GravityMonitorConfig::seed();
  mc.gyro_gate = 4.0;  // the sway peaks at ~1.8 rad/s
  GravityMonitor f1(mc);
  PlainClock clock;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  std::bernoulli_distribution keep(0.7);
  const double period = 1.0 / s.rate;
  int run = 0;
  std::size_t previous = 0;
  for (std::size_t i = 1; i < gait.size(); ++i) {
    if (k.irregular && !keep(rng)) continue;
    const test::GaitSample& d = gait[i];
    const double stamp = k.irregular ? d.t + period * jitter(rng) : d.t;
    clock.tick(stamp);
    const auto& m = f1.step(d.accel, &d.gyro, clock.dt(), clock.median());
    HybridInput in;
    in.stamp = stamp;
    in.gyro = d.gyro;
    in.accel = d.accel;
    in.qri = m.qri;
    in.gamma_f = m.gamma_f;
    run = m.qri ? run + 1 : 0;
    if (k.window) {
      in.window_given = true;
      // A window that sometimes overruns the QRI run (the estimator must reject those).
      in.window = (i % 7 == 0) ? run : std::min(run - 1, 60);
      in.gamma_aew = in.window >= 25;
      in.rate = (d.euler - gait[previous].euler).head<2>() / period;
    }
    previous = i;
    const HybridOutput& o = est.step(in);
    const ReferenceOutput r = ref.step(in, clock.dt(), clock.median());
    ASSERT_EQ(o.dt, clock.dt()) << i;
    ASSERT_EQ(o.gamma_theta, r.gamma_theta) << i;
    ASSERT_EQ(o.gamma_d, r.gamma_d) << i;
    result->add(o, r, std::abs(clock.dt() - clock.median()) > 1e-3 * period);
    ASSERT_LT((o.euler - r.euler).cwiseAbs().maxCoeff(), 1e-9) << i;
  }
}

class HybridReference : public ::testing::TestWithParam<Case> {};

TEST_P(HybridReference, EstimatorAgreesWithThePlainImplementation) {
  const Case& k = GetParam();
  Disagreement d;
  ASSERT_NO_FATAL_FAILURE(run_side_by_side(k, reference_gait(), &d));
  // Rounding only: measured ≤ 3e-13 over the 8000 steps.
  EXPECT_LT(d.worst_q, 1e-10);
  EXPECT_LT(d.worst_p, 1e-10);
  EXPECT_LT(d.worst_nis, 1e-10);
  EXPECT_LT(d.worst_drift, 1e-10);
  EXPECT_GT(d.updates, k.irregular ? 1400 : 2000);
  if (k.window) {
    EXPECT_GT(d.drift_updates, k.irregular ? 300 : 500);
    if (k.irregular) {
      EXPECT_GT(d.irregular_windows, 100);  // the stamped fits were exercised
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Modes, HybridReference,
    ::testing::Values(
        Case{"HybridNoWindow", HybridMode::kHybrid, DriftState::kEulerRate, false,
             DriftMeasurement::kWindow},
        Case{"HybridSeedMeasurement", HybridMode::kHybrid, DriftState::kEulerRate, true,
             DriftMeasurement::kSeed},
        Case{"HybridWindowSlope", HybridMode::kHybrid, DriftState::kEulerRate, true,
             DriftMeasurement::kWindow},
        Case{"HybridBodyBias", HybridMode::kHybrid, DriftState::kBodyBias, true,
             DriftMeasurement::kWindow},
        Case{"Standard", HybridMode::kStandard, DriftState::kEulerRate, false,
             DriftMeasurement::kWindow},
        Case{"SeedEulerPropagation", HybridMode::kHybrid, DriftState::kEulerRate, true,
             DriftMeasurement::kWindow, Propagation::kEuler},
        Case{"StandardEulerPropagation", HybridMode::kStandard, DriftState::kEulerRate, false,
             DriftMeasurement::kWindow, Propagation::kEuler},
        Case{"HybridWindowSlopeIrregularStamps", HybridMode::kHybrid, DriftState::kEulerRate, true,
             DriftMeasurement::kWindow, Propagation::kExact, true},
        Case{"HybridBodyBiasIrregularStamps", HybridMode::kHybrid, DriftState::kBodyBias, true,
             DriftMeasurement::kWindow, Propagation::kExact, true},
        Case{"StandardIrregularStamps", HybridMode::kStandard, DriftState::kEulerRate, false,
             DriftMeasurement::kWindow, Propagation::kExact, true}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace fusegraph::hybrid
