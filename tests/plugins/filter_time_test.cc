// Time from the stamps in extended_kalman_filter and kalman_filter (form: continuous), issue 10
// item 6. References: the closed form of a constant rotation; the per-step discretisation of
// framework/include/fusegraph/linear_system.hpp (Eigen's Padé exponential, Van Loan) against the
// node's allocation-free one; a textbook Kalman filter run with those matrices on the same
// irregular stamps.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <random>

#include "continuous_discretizer.hpp"
#include "filter_test_util.hpp"
#include "fusegraph/math/linear_system.hpp"
#include "fusegraph/math/rotation.hpp"
#include "fusegraph/math/sample_clock.hpp"
#include "orientation_ekf.hpp"
#include "six_state_ekf.hpp"

namespace fusegraph::math_test {
namespace {

// dt = T (1 ± 20 %), 30 % of the samples dropped.
std::vector<double> irregular_stamps(int count, double period, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  std::bernoulli_distribution keep(0.7);
  std::vector<double> t;
  double clock = 1.0;
  while (static_cast<int>(t.size()) < count) {
    clock += period * (1.0 + jitter(rng));
    if (t.empty() || keep(rng)) t.push_back(clock);
  }
  return t;
}

// A regular grid with 30 % of the samples dropped (the first five kept): the median dt is T
// throughout, so sums of dt·T̄ have a closed form.
std::vector<double> dropped_stamps(int count, double period, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution keep(0.7);
  std::vector<double> t;
  for (int k = 0; static_cast<int>(t.size()) < count; ++k) {
    if (k < 5 || keep(rng)) t.push_back(1.0 + k * period);
  }
  return t;
}

TEST(EkfTime, ConstantRotationIntegratesExactlyWithIrregularStamps) {
  const Eigen::Vector3d omega = 1.5 * Eigen::Vector3d(0.2, 0.3, -0.9).normalized();
  ekf::OrientationEkfSettings s;
  s.initial_bias = Eigen::Vector3d::Zero();
  ekf::OrientationEkf f(s);
  const std::vector<double> t = irregular_stamps(2000, 0.005, 4);
  SampleClock clock;
  const Eigen::Vector3d level(0, 0, 9.81);
  for (std::size_t k = 0; k < t.size(); ++k) {
    clock.tick(t[k]);
    // The first sample initialises from the (level) accelerometer; then gyro only.
    f.step(omega, level, k == 0, clock.dt(), clock.median_dt());
  }
  const Eigen::Quaterniond truth = rotation::quaternion_exp<double>(omega * (t.back() - t[0]));
  EXPECT_LT(f.quaternion().angularDistance(truth), 1e-9) << "elapsed " << t.back() - t[0];
}

TEST(EkfTime, SixStateYawAdvancesByTheElapsedTime) {
  // Level, rotation about the vertical: the seed's θ⁺ = θ + dt·E(θ̄)·ω is exact here (E = I).
  ekf::SixStateEkf f;
  const std::vector<double> t = irregular_stamps(1500, 0.004, 6);
  SampleClock clock;
  for (std::size_t k = 0; k < t.size(); ++k) {
    clock.tick(t[k]);
    f.step(Eigen::Vector3d(0, 0, 0.2), Eigen::Vector3d(0, 0, 9.81), k == 0, Eigen::Vector2d::Zero(),
           false, true, false, clock.dt(), clock.median_dt());
  }
  EXPECT_NEAR(f.euler()(2), 0.2 * (t.back() - t[0]), 1e-12);
  EXPECT_NEAR(f.euler()(0), 0.0, 1e-15);
}

TEST(EkfTime, ProcessNoiseGrowsWithTheElapsedTime) {
  // Predict only, level and still: the roll variance grows by dt·T̄·σ_ω² per sample, i.e. by
  // elapsed·T̄·σ_ω² in all (plus the bias uncertainty integrated: exactly computable as well, but
  // set to zero here with a zero bias random walk and bias std ~ 0).
  ekf::OrientationEkfSettings s;
  s.bias_random_walk = 0.0;
  s.initial_bias_std = 1e-12;
  s.gyro_noise = 3e-3;
  ekf::OrientationEkf f(s);
  const std::vector<double> t = dropped_stamps(3000, 0.005, 8);
  SampleClock clock;
  for (std::size_t k = 0; k < t.size(); ++k) {
    clock.tick(t[k]);
    f.step(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), k == 0, clock.dt(),
           clock.median_dt());
  }
  const double expected = s.initial_angle_std * s.initial_angle_std +
                          (t.back() - t[0]) * clock.median_dt() * s.gyro_noise * s.gyro_noise;
  EXPECT_NEAR(f.filter().covariance()(0, 0), expected, 1e-9 * expected);
}

class EkfTimeNode : public TempDirTest {};

TEST_F(EkfTimeNode, LongGapReinitialisesTheTiltAtTheNextAccelerometerSample) {
  // Level for 1 s at 200 Hz, a 2 s hole, then tilted 0.5 rad in pitch: the sample after the hole
  // re-acquires (no integration across it), the report counts it.
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,gx,gy,gz,ax,ay,az\n";
  const Eigen::Vector3d tilted =
      9.81 * rotation::gravity_direction<double>(Eigen::Vector3d(0.0, 0.5, 0.0));
  for (int k = 0; k < 200; ++k) csv << k * 0.005 << ",0.3,0,0,0,0,9.81\n";
  for (int k = 0; k < 10; ++k) {
    csv << 3.0 + k * 0.005 << ",0,0,0," << tilted(0) << "," << tilted(1) << "," << tilted(2)
        << "\n";
  }
  file("gap.csv", csv.str());
  const std::string yaml =
      "nodes:\n" + imu_source_yaml("gap.csv") +
      "  ekf: {type: extended_kalman_filter, params: {max_gap_s: 0.5}}\n" +
      out_csv_sink_yaml("euler, covariance") +
      "connections: [imu.gyro -> ekf.gyro, imu.accel -> ekf.accel, ekf.euler -> out.euler,\n"
      "  ekf.covariance -> out.covariance]\n";
  RunSummary summary;
  const Table out = run_to_table(yaml, &summary);
  EXPECT_EQ(report_count(summary, "ekf", "long stamp gaps"), 1);
  EXPECT_EQ(report_count(summary, "ekf", "tilt re-acquisitions"), 1);
  ASSERT_EQ(out.rows(), 210u);
  EXPECT_NEAR(out.at("euler.pitch")[200], 0.5, 1e-9) << "re-initialised from the accelerometer";
  EXPECT_NEAR(out.at("covariance.00")[200], 0.035 * 0.035, 1e-12) << "initial roll variance";
}

TEST(ContinuousDiscretizer, MatchesPadeAndVanLoanForAnyStep) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int states = 1 + trial % 4, inputs = trial % 3;
    Eigen::MatrixXd a(states, states), b(states, inputs), l(states, states);
    for (int i = 0; i < a.size(); ++i) a.data()[i] = 0.7 * n(rng);
    for (int i = 0; i < b.size(); ++i) b.data()[i] = n(rng);
    for (int i = 0; i < l.size(); ++i) l.data()[i] = n(rng);
    const Eigen::MatrixXd qc = l * l.transpose();
    kalman_filter::ContinuousDiscretizer d(a, b, qc);
    for (double dt : {1e-4, 0.0037, 0.05, 0.3, 1.0}) {
      d.discretize(dt);
      const linear_system::DiscreteModel ref = linear_system::discretize(a, b, dt);
      const Eigen::MatrixXd q_ref = linear_system::van_loan_process_noise(a, qc, dt);
      const double scale = 1.0 + ref.phi.norm();
      EXPECT_LT((d.phi() - ref.phi).norm(), 1e-11 * scale) << trial << " dt " << dt;
      if (inputs > 0) {
        EXPECT_LT((d.gamma() - ref.gamma).norm(), 1e-11 * (1.0 + ref.gamma.norm()));
      }
      EXPECT_LT((d.process_noise() - q_ref).norm(), 1e-10 * (1.0 + q_ref.norm()))
          << trial << " dt " << dt;
      EXPECT_EQ((d.process_noise() - d.process_noise().transpose()).norm(), 0.0);
    }
  }
}

class KalmanTimeNode : public TempDirTest {};

TEST_F(KalmanTimeNode, ContinuousFormOnIrregularStampsMatchesPerStepDiscretisation) {
  // A damped oscillator with an input, measured in position; stamps jittered with drops and a 1 s
  // hole. Reference: a textbook KF with Φ, Γ, Q from linear_system.hpp for each step's dt.
  Eigen::Matrix2d a;
  a << 0, 1, -4, -0.6;
  const Eigen::Vector2d b(0, 1);
  Eigen::Matrix2d qc;
  qc << 0, 0, 0, 0.5;
  const double r = 0.04;
  std::vector<double> t = irregular_stamps(800, 0.01, 21);
  for (std::size_t k = 400; k < t.size(); ++k) t[k] += 1.0;  // a long gap, bridged exactly
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,u,y1\n";
  std::vector<double> u(t.size()), y(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    u[k] = std::sin(0.7 * t[k]);
    y[k] = std::cos(2.0 * t[k]) + 0.2 * n(rng);
    csv << t[k] << "," << u[k] << ",";
    if (k % 9 != 4) csv << y[k];  // some measurements missing
    csv << "\n";
  }
  file("in.csv", csv.str());
  const std::string yaml =
      "nodes:\n"
      "  src: {type: csv_source, params: {path: in.csv, outputs: {u: {type: 'vector<1>', "
      "columns: [u]}, y: {type: 'vector<1>', columns: [y1]}}}}\n"
      "  kf: {type: kalman_filter, params: {form: continuous, A: [[0, 1], [-4, -0.6]],\n"
      "       B: [[0], [1]], C: [[1, 0]], Qc: [[0, 0], [0, 0.5]], R: [[0.04]], x0: [1, 0]}}\n" +
      out_csv_sink_yaml("state, covariance") +
      "connections: [src.u -> kf.u, src.y -> kf.y, kf.state -> out.state,\n"
      "              kf.covariance -> out.covariance]\n";
  RunSummary summary;
  const Table out = run_to_table(yaml, &summary);
  EXPECT_EQ(report_count(summary, "kf", "long stamp gaps"), 1);
  EXPECT_GT(report_count(summary, "kf", "stamp gaps"), 100);
  ASSERT_EQ(out.rows(), t.size());
  Eigen::Vector2d x(1, 0);
  Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
  const Eigen::RowVector2d h(1, 0);
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (k > 0) {  // input_timing previous: u[k−1] drives the step into k
      const double dt = t[k] - t[k - 1];
      const linear_system::DiscreteModel m = linear_system::discretize(a, b, dt);
      const Eigen::MatrixXd q = linear_system::van_loan_process_noise(a, qc, dt);
      x = m.phi * x + m.gamma * u[k - 1];
      p = m.phi * p * m.phi.transpose() + q;
    }
    if (k % 9 != 4) {
      const double s = (h * p * h.transpose())(0) + r;
      const Eigen::Vector2d gain = p * h.transpose() / s;
      x += gain * (y[k] - h * x);
      p = (Eigen::Matrix2d::Identity() - gain * h) * p;
    }
    ASSERT_NEAR(out.at("state.0")[k], x(0), 1e-9) << k;
    ASSERT_NEAR(out.at("state.1")[k], x(1), 1e-9) << k;
    ASSERT_NEAR(out.at("covariance.00")[k], p(0, 0), 1e-9) << k;
    ASSERT_NEAR(out.at("covariance.11")[k], p(1, 1), 1e-9) << k;
  }
}

TEST_F(KalmanTimeNode, DiscreteQOfTheContinuousFormScalesWithDt) {
  // form: continuous with a discrete Q: Q is one median sample's, a step of dt gets Q·dt/T̄.
  // Random walk (A = 0, no input), no measurement: P[k] = P0 + Σ Q·dt/T̄ = P0 + Q·elapsed/T̄.
  const std::vector<double> t = dropped_stamps(500, 0.02, 2);
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,y1\n";
  for (double s : t) csv << s << ",\n";
  file("in.csv", csv.str());
  const std::string yaml =
      "nodes:\n"
      "  src: {type: csv_source, params: {path: in.csv, outputs: {y: {type: 'vector<1>', "
      "columns: [y1]}}}}\n"
      "  kf: {type: kalman_filter, params: {form: continuous, A: [[0]], C: [[1]], Q: [[0.01]],\n"
      "       R: [[1]], P0: [[2]]}}\n" +
      out_csv_sink_yaml("covariance") +
      "connections: [src.y -> kf.y, kf.covariance -> out.covariance]\n";
  const Table out = run_to_table(yaml);
  SampleClock clock;
  for (double s : t) clock.tick(s);  // the same median as the node's (same stamps)
  ASSERT_EQ(out.header.size(), 2u);  // t and the one covariance cell
  EXPECT_NEAR(out.at(out.header[1]).back(), 2.0 + 0.01 * (t.back() - t[0]) / clock.median_dt(),
              1e-9);
}

}  // namespace
}  // namespace fusegraph::math_test
