// extended_kalman_filter plugin: the Jet Jacobians of both models against the §6.2 matrices and
// finite differences, A_ηp against the seed's printed matrix (equal except entry (2,3), §10.4),
// convergence on synthetic data, NaN inputs counted, pitch at ±90° held at 89° (ALGORITHM §9),
// and the graph node end to end.
#include <Eigen/Dense>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "filter_test_util.hpp"
#include "orientation_ekf.hpp"
#include "six_state_ekf.hpp"

namespace fusegraph::math_test {
namespace {

using ekf::OrientationEkf;
using ekf::OrientationModel;
using ekf::SixStateEkf;
using ekf::SixStateModel;
constexpr double kG = 9.81;

// The seed's explicit A_ηp (slide "Φ", ALGORITHM §6.2), transcribed as printed.
Eigen::Matrix3d seed_a_eta(const Eigen::Vector3d& th, double a1x, double a2x, double a1y,
                           double a2y) {
  const double s1 = std::sin(th[0]), c1 = std::cos(th[0]), c2 = std::cos(th[1]),
               t2 = std::tan(th[1]), ax = (a1x + a2x) / 2;
  Eigen::Matrix3d m;
  m << ax, t2 * s1 * c1 * (a1y - a2y), c2 * t2 * (s1 * s1 * a1y + c1 * c1 * a2y - ax),  //
      0, c1 * c1 * a1y + s1 * s1 * a2y, c2 * c1 * s1 * (a2y - a1y),                     //
      0, s1 * c1 * (a1y - a2y) / c2, s1 * s1 * a1y + c1 * c1 * a2y;
  return -m;
}

TEST(SixStateModel, EtaTransitionMatchesSeedExceptEntry23) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> ang(-1.2, 1.2), coef(-1.0, -0.9);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d th(ang(rng), ang(rng), ang(rng));
    const double a1x = coef(rng), a2x = coef(rng), a1y = coef(rng), a2y = coef(rng);
    const Eigen::Matrix3d ours =
        ekf::eta_transition(th, Eigen::Vector3d((a1x + a2x) / 2, a1y, a2y));
    const Eigen::Matrix3d seed = seed_a_eta(th, a1x, a2x, a1y, a2y);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        if (i == 1 && j == 2) continue;
        EXPECT_NEAR(ours(i, j), seed(i, j), 1e-12) << i << "," << j;
      }
    // Entry (2,3): the seed has the opposite sign (a_2y − a_1y vs a_1y − a_2y).
    EXPECT_NEAR(ours(1, 2), -seed(1, 2), 1e-12);
    if (std::abs(seed(1, 2)) > 1e-6) {
      EXPECT_GT(std::abs(ours(1, 2) - seed(1, 2)), 1e-7);
    }
  }
}

TEST(SixStateModel, JetJacobiansArePhiAndGammaOfSection62) {
  using Filter = SixStateEkf::Filter;
  SixStateModel m;
  m.dt = 0.01;
  const Eigen::Vector3d th(0.3, -0.4, 1.0);
  m.e_bar = rotation::euler_rate_matrix<double>(th);
  m.a_eta = ekf::eta_transition(th, Eigen::Vector3d(-0.99, -0.98, -0.97));
  m.rate_from_gyro = Eigen::Vector2d(0.1, -0.2);
  Filter::StateVector x;
  x << th, 0.01, -0.02, 0.03;
  const Filter::InputVector u(0.5, -0.3, 0.2);
  Filter::StateVector fx;
  Filter::StateMatrix f_x;
  Filter::InputJacobian f_u;
  Filter::propagate_with_jacobians(m, x, u, fx, f_x, f_u);
  Filter::StateMatrix phi = Filter::StateMatrix::Zero();
  phi.topLeftCorner<3, 3>().setIdentity();
  phi.topRightCorner<3, 3>() = m.dt * Eigen::Matrix3d::Identity();
  phi.bottomRightCorner<3, 3>() = m.a_eta;
  EXPECT_LT((f_x - phi).norm(), 1e-15);
  Filter::InputJacobian gamma = Filter::InputJacobian::Zero();
  gamma.topRows<3>() = m.dt * m.e_bar;
  EXPECT_LT((f_u - gamma).norm(), 1e-15);
  Filter::MeasVector hx;
  Filter::MeasJacobian h_x;
  Filter::measure_with_jacobian(m, x, hx, h_x);
  Filter::MeasJacobian h = Filter::MeasJacobian::Zero();
  h(0, 0) = h(1, 1) = h(2, 3) = h(3, 4) = 1.0;
  EXPECT_EQ((h_x - h).norm(), 0.0);
  EXPECT_NEAR(hx[2], x[3] + 0.1, 1e-15);
}

TEST(OrientationModel, JetJacobiansEqualFiniteDifferencesForBothPropagations) {
  using Filter = OrientationEkf::Filter;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> ang(-1.3, 1.3), w(-4, 4);
  for (bool exact : {true, false}) {
    OrientationModel m;
    m.dt = 0.01;
    m.exact = exact;
    for (int trial = 0; trial < 50; ++trial) {
      Filter::StateVector x;
      x << ang(rng), ang(rng) * 0.9, ang(rng), 0.01 * w(rng), 0.01 * w(rng), 0.01 * w(rng);
      const Filter::InputVector u(w(rng), w(rng), w(rng));
      Filter::StateVector fx;
      Filter::StateMatrix f_x;
      Filter::InputJacobian f_u;
      Filter::propagate_with_jacobians(m, x, u, fx, f_x, f_u);
      const double h = 1e-6;
      for (int j = 0; j < 6; ++j) {
        Filter::StateVector d = Filter::StateVector::Zero();
        d[j] = h;
        Filter::StateVector col = m.f<double>(x + d, u) - m.f<double>(x - d, u);
        for (int i : {0, 2}) col[i] = rotation::wrap_angle(col[i]);
        EXPECT_LT((col / (2 * h) - f_x.col(j)).norm(), 1e-7) << "exact=" << exact << " col " << j;
      }
      for (int j = 0; j < 3; ++j) {
        Filter::InputVector d = Filter::InputVector::Zero();
        d[j] = h;
        Filter::StateVector col = m.f<double>(x, u + d) - m.f<double>(x, u - d);
        for (int i : {0, 2}) col[i] = rotation::wrap_angle(col[i]);
        EXPECT_LT((col / (2 * h) - f_u.col(j)).norm(), 1e-7);
      }
      // Euler propagation: F_u = −F_x(bias block) = T·E(θ) (analytic).
      if (!exact) {
        const Eigen::Matrix3d e = rotation::euler_rate_matrix<double>(Eigen::Vector3d(x.head<3>()));
        EXPECT_LT((f_u.topRows<3>() - m.dt * e).norm(), 1e-14);
        EXPECT_LT((f_x.topRightCorner<3, 3>() + m.dt * e).norm(), 1e-14);
      }
    }
  }
}

// Synthetic IMU: rotation with a known rate profile, gyro with a constant bias and noise, the
// accelerometer reading g·u(θ) + noise. The EKF must track roll/pitch and learn the bias.
// Squared roll/pitch error, roll difference wrapped (roll passes ±π in the test motion).
double tilt_error2(const Eigen::Vector3d& est, const Eigen::Vector3d& truth) {
  const double dr = rotation::wrap_angle(est[0] - truth[0]), dp = est[1] - truth[1];
  return dr * dr + dp * dp;
}

struct Truth {
  std::vector<Eigen::Vector3d> gyro, accel, euler;
};
Truth simulate(int n, double dt, const Eigen::Vector3d& bias, double max_pitch = 0.5) {
  std::mt19937_64 rng(43);
  std::normal_distribution<double> gn(0, 2e-3), an(0, 0.05);
  Truth t;
  Eigen::Quaterniond q = rotation::euler_to_quaternion<double>(Eigen::Vector3d(0.2, -0.1, 0.0));
  for (int k = 0; k < n; ++k) {
    const double time = k * dt;
    const Eigen::Vector3d w(0.6 * std::sin(0.7 * time), max_pitch * std::cos(0.5 * time),
                            0.3 * std::sin(0.2 * time));
    const Eigen::Vector3d e = rotation::quaternion_to_euler<double>(q);
    t.euler.push_back(e);
    t.accel.push_back(kG * rotation::gravity_direction<double>(e) +
                      Eigen::Vector3d(an(rng), an(rng), an(rng)));
    t.gyro.push_back(w + bias + Eigen::Vector3d(gn(rng), gn(rng), gn(rng)));
    q = rotation::propagate_attitude<double>(q, w, dt);
  }
  return t;
}

TEST(OrientationEkf, TracksTiltAndLearnsGyroBias) {
  const double dt = 0.005;
  const Eigen::Vector3d bias(0.02, -0.015, 0.01);
  const Truth t = simulate(12000, dt, bias);
  ekf::OrientationEkfSettings s;
  OrientationEkf f(s);
  double sq = 0;
  int count = 0;
  for (size_t k = 0; k < t.gyro.size(); ++k) {
    f.step(t.gyro[k], t.accel[k], true, dt, dt);
    ASSERT_TRUE(f.filter().state().allFinite());
    if (k > 6000) {
      sq += tilt_error2(f.euler(), t.euler[k]);
      ++count;
    }
  }
  const double rms = std::sqrt(sq / count);
  std::cout << "orientation EKF roll/pitch RMS " << rms << " rad, bias error "
            << (f.bias() - bias).transpose() << "\n";
  EXPECT_LT(rms, 0.006) << "roll/pitch RMS (rad)";
  EXPECT_LT((f.bias().head<2>() - bias.head<2>()).norm(), 5e-3);
}

TEST(OrientationEkf, PitchThroughNinetyDegreesIsHeldAt89) {
  const double dt = 0.005;
  OrientationEkf f(ekf::OrientationEkfSettings{});
  ASSERT_TRUE(f.step(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, kG), true, 0.0, 0.0));
  // Pitch up at 1 rad/s for 2 s (to ~115°), accelerometer unavailable.
  for (int k = 0; k < 400; ++k) {
    f.step(Eigen::Vector3d(0, 1.0, 0), Eigen::Vector3d::Zero(), false, dt, dt);
  }
  EXPECT_NEAR(f.euler()[1], rotation::kMaxPitch, 1e-12);
  EXPECT_GT(f.pitch_clamps(), 0);
  EXPECT_TRUE(f.filter().covariance().allFinite());
  // Then a measurement at exactly 90° keeps everything finite.
  f.step(Eigen::Vector3d::Zero(), Eigen::Vector3d(-kG, 0, 0), true, dt, dt);
  EXPECT_TRUE(f.filter().state().allFinite());
  EXPECT_TRUE(f.filter().covariance().allFinite());
  EXPECT_LE(std::abs(f.euler()[1]), rotation::kMaxPitch);
}

TEST(SixStateEkf, TracksTiltWithRowSwitching) {
  const double dt = 0.005;
  const Truth t = simulate(8000, dt, Eigen::Vector3d(0.01, -0.01, 0.0), 0.3);
  ekf::SixStateEkfSettings s;
  SixStateEkf f(s);
  double sq = 0;
  int count = 0;
  for (size_t k = 0; k < t.gyro.size(); ++k) {
    const bool theta_on = (k / 200) % 2 == 0;  // γ_θ off half of the time
    f.step(t.gyro[k], t.accel[k], true, Eigen::Vector2d::Zero(), false, theta_on, false, dt, dt);
    EXPECT_EQ(f.last_mask(), k == 0 ? 0u : (theta_on ? 0b0011u : 0u));
    ASSERT_TRUE(f.filter().state().allFinite());
    if (k > 4000) {
      sq += tilt_error2(f.euler(), t.euler[k]);
      ++count;
    }
  }
  std::cout << "six-state EKF roll/pitch RMS " << std::sqrt(sq / count) << " rad\n";
  EXPECT_LT(std::sqrt(sq / count), 0.02);
}

class EkfNodeTest : public TempDirTest {};

TEST_F(EkfNodeTest, GraphRunCountsNaNInputsAndNeverEmitsNaN) {
  const Truth t = simulate(400, 0.005, Eigen::Vector3d::Zero());
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,gx,gy,gz,ax,ay,az\n";
  for (size_t k = 0; k < t.gyro.size(); ++k) {
    csv << 0.005 * k;
    for (int i = 0; i < 3; ++i) csv << "," << (k == 50 && i == 1 ? std::nan("") : t.gyro[k][i]);
    for (int i = 0; i < 3; ++i) {
      if (k == 80 || k == 81) {
        csv << ",";
      } else if (k == 90 && i == 0) {
        csv << ",inf";
      } else {
        csv << "," << t.accel[k][i];
      }
    }
    csv << "\n";
  }
  file("imu.csv", csv.str());
  for (const std::string model : {"orientation", "six_state"}) {
    SCOPED_TRACE(model);
    const std::string yaml =
        "nodes:\n" + imu_source_yaml("imu.csv") +
        "  ekf: {type: extended_kalman_filter, params: {model: " + model + "}}\n" +
        out_csv_sink_yaml("euler, quaternion, nis") +
        "connections: [imu.gyro -> ekf.gyro, imu.accel -> ekf.accel, ekf.euler -> out.euler,\n"
        "  ekf.quaternion -> out.quaternion, ekf.nis -> out.nis]\n";
    RunSummary s;
    const Table out = run_to_table(yaml, &s);
    EXPECT_EQ(report_count(s, "ekf", "gyro_missing"), 1);
    EXPECT_EQ(report_count(s, "ekf", "accel_missing"), 3);
    ASSERT_EQ(out.rows(), t.gyro.size());
    for (size_t k = 0; k < out.rows(); ++k) {
      ASSERT_TRUE(std::isfinite(out.at("euler.roll")[k])) << k;
      const Eigen::Vector4d q(out.at("quaternion.w")[k], out.at("quaternion.x")[k],
                              out.at("quaternion.y")[k], out.at("quaternion.z")[k]);
      ASSERT_NEAR(q.norm(), 1.0, 1e-12);
      // k = 50: the gyro sample is missing, so the step is skipped (estimate held, no update).
      const bool no_update = k == 0 || k == 50 || k == 80 || k == 81 || k == 90;
      EXPECT_EQ(std::isnan(out.at("nis")[k]), no_update) << k;
    }
    EXPECT_NEAR(rotation::wrap_angle(out.at("euler.roll").back() - t.euler.back()[0]), 0.0, 0.03);
    EXPECT_NEAR(out.at("euler.pitch").back(), t.euler.back()[1], 0.03);
  }
}

TEST_F(EkfNodeTest, UnknownModelIsAConfigError) {
  file("imu.csv", "t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,9.81\n");
  const std::string yaml = "nodes:\n" + imu_source_yaml("imu.csv") +
                           "  ekf: {type: extended_kalman_filter, params: {model: nine_state}}\n"
                           "connections: [imu.gyro -> ekf.gyro, imu.accel -> ekf.accel]\n";
  EXPECT_THROW(build_graph(yaml, dir_.string()), ConfigError);
  const std::string tau =
      "nodes:\n" + imu_source_yaml("imu.csv") +
      "  ekf: {type: extended_kalman_filter, params: {model: orientation, tau_s: [1, 2]}}\n"
      "connections: [imu.gyro -> ekf.gyro, imu.accel -> ekf.accel]\n";
  try {
    build_graph(tau, dir_.string());
    ADD_FAILURE() << "six_state key accepted by the orientation model";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tau_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fusegraph::math_test

namespace fusegraph::math_test {
namespace {

// configs/ekf.yaml runs as shipped (both models), on generated data put in place of its input.
TEST_F(EkfNodeTest, ShippedConfigRunsForBothModels) {
  const std::string config = std::string(FUSEGRAPH_SOURCE_DIR) + "/configs/ekf.yaml";
  const Truth t = simulate(600, 0.005, Eigen::Vector3d(0.01, 0.0, 0.0));
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,gx,gy,gz,ax,ay,az\n";
  for (size_t k = 0; k < t.gyro.size(); ++k) {
    csv << 0.005 * k << "," << t.gyro[k][0] << "," << t.gyro[k][1] << "," << t.gyro[k][2] << ","
        << t.accel[k][0] << "," << t.accel[k][1] << "," << t.accel[k][2] << "\n";
  }
  const std::string input = file("walk.csv", csv.str());
  for (const std::string model : {"orientation", "six_state"}) {
    Graph g = Graph::from_file(
        config, test_support::static_graph_options(
                    {"imu.path=" + input, "out.path=" + path("ekf.csv"), "ekf.model=" + model}));
    g.run();
    const Table out = read_csv(path("ekf.csv"));
    ASSERT_EQ(out.rows(), t.gyro.size());
    EXPECT_NEAR(rotation::wrap_angle(out.at("euler.roll").back() - t.euler.back()[0]), 0, 0.02);
    EXPECT_NEAR(out.at("euler.pitch").back() - t.euler.back()[1], 0, 0.02);
  }
}

}  // namespace
}  // namespace fusegraph::math_test

namespace fusegraph::math_test {
namespace {

// six_state with its optional ports: γ_θ, γ_d from the file switch the rows; with both off the
// step is predict-only (no innovation, no NIS), with γ_d on the tilt-rate rows are used.
TEST_F(EkfNodeTest, SixStateSwitchPortsGateTheRows) {
  const Truth t = simulate(300, 0.005, Eigen::Vector3d::Zero(), 0.2);
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,gx,gy,gz,ax,ay,az,rx,ry,gt,gd\n";
  for (size_t k = 0; k < t.gyro.size(); ++k) {
    const int gt = (k / 50) % 2 == 0 ? 1 : 0;  // γ_θ on, off, on, ...
    const int gd = k >= 200 ? 1 : 0;
    csv << 0.005 * k << "," << t.gyro[k][0] << "," << t.gyro[k][1] << "," << t.gyro[k][2] << ","
        << t.accel[k][0] << "," << t.accel[k][1] << "," << t.accel[k][2] << ",0,0," << gt << ","
        << gd << "\n";
  }
  file("imu.csv", csv.str());
  const std::string yaml =
      "nodes:\n" +
      imu_source_yaml("imu.csv",
                      ", rate: {type: 'vector<2>', columns: [rx, ry]}, gt: {type: flag, "
                      "columns: [gt]}, gd: {type: flag, columns: [gd]}") +
      "  ekf: {type: extended_kalman_filter, params: {model: six_state, tilt_rate_input: true,\n"
      "        switch_inputs: true}}\n" +
      out_csv_sink_yaml("euler, innovation, nis") +
      "connections: [imu.gyro -> ekf.gyro, imu.accel -> ekf.accel, imu.rate -> ekf.tilt_rate,\n"
      "  imu.gt -> ekf.gamma_theta, imu.gd -> ekf.gamma_d, ekf.euler -> out.euler,\n"
      "  ekf.innovation -> out.innovation, ekf.nis -> out.nis]\n";
  const Table out = run_to_table(yaml);
  ASSERT_EQ(out.rows(), t.gyro.size());
  for (size_t k = 1; k < out.rows(); ++k) {
    const bool gt = (k / 50) % 2 == 0, gd = k >= 200;
    EXPECT_EQ(std::isnan(out.at("nis")[k]), !gt && !gd) << k;
    EXPECT_EQ(std::isnan(out.at("innovation.3")[k]), !gt && !gd) << k;
    ASSERT_TRUE(std::isfinite(out.at("euler.pitch")[k]));
  }
}

}  // namespace
}  // namespace fusegraph::math_test
