// kalman_filter plugin through a csv_source → kalman_filter → csv_sink graph: outputs against a
// textbook KF written here (explicit inverse, standard covariance form; its prediction, gain and
// Gaussian log-likelihood with an explicit determinant), both input timings,
// missing and NaN measurements, the continuous form against closed forms, and config errors.
#include <Eigen/Dense>
#include <random>

#include "filter_test_util.hpp"

namespace fusegraph::math_test {
namespace {

class KalmanFilterNodeTest : public TempDirTest {
 protected:
  // Random data: rows t, u, y1, y2; rows in `missing` have empty y; row 7 has a NaN in y1.
  std::string write_input(int rows, std::vector<Eigen::Vector2d>& ys, std::vector<double>& us,
                          std::vector<bool>& valid) {
    std::mt19937_64 rng(31);
    std::normal_distribution<double> n(0, 1);
    std::ostringstream s;
    s.precision(17);
    s << "t,u,y1,y2\n";
    for (int k = 0; k < rows; ++k) {
      const double u = n(rng);
      const Eigen::Vector2d y(n(rng), n(rng));
      const bool ok = k != 0 && k % 5 != 3 && k != 7;
      us.push_back(u);
      ys.push_back(y);
      valid.push_back(ok);
      s << 0.01 * k << "," << u << ",";
      if (k == 7) {
        s << "nan," << y[1] << "\n";
      } else if (ok) {
        s << y[0] << "," << y[1] << "\n";
      } else {
        s << ",\n";
      }
    }
    return file("in.csv", s.str());
  }

  std::string pipeline(const std::string& kf_params) const {
    return "nodes:\n"
           "  src: {type: csv_source, params: {path: in.csv, outputs: {u: {type: 'vector<1>', "
           "columns: [u]}, y: {type: 'vector<2>', columns: [y1, y2]}}}}\n"
           "  kf:\n    type: kalman_filter\n    params:\n" +
           kf_params +
           out_csv_sink_yaml(
               "state, covariance, nis, "
               "xp, pp, gain, ll") +
           "connections:\n"
           "  - src.u -> kf.u\n  - src.y -> kf.y\n"
           "  - kf.state -> out.state\n  - kf.covariance -> out.covariance\n"
           "  - kf.nis -> out.nis\n  - kf.state_predicted -> out.xp\n"
           "  - kf.covariance_predicted -> out.pp\n  - kf.gain -> out.gain\n"
           "  - kf.log_likelihood -> out.ll\n";
  }
};

const char* kModel =
    "      Phi: [[0.9, 0.1, 0.0], [-0.05, 0.95, 0.02], [0.0, 0.1, 0.8]]\n"
    "      Gamma: [[0.0], [0.1], [0.5]]\n"
    "      H: [[1.0, 0.0, 0.5], [0.0, 1.0, -0.3]]\n"
    "      D: [[0.2], [0.0]]\n"
    "      d: [0.1, -0.4]\n"
    "      Q: [[0.01, 0.002, 0.0], [0.002, 0.02, 0.0], [0.0, 0.0, 0.03]]\n"
    "      R: [[0.3, 0.05], [0.05, 0.2]]\n"
    "      x0: [1.0, -1.0, 0.5]\n"
    "      P0: [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.5]]\n";

// kModel as matrices, for the textbook filter.
struct TextbookModel {
  Eigen::Matrix3d phi, q, p0;
  Eigen::Vector3d gamma, x0;
  Eigen::Matrix<double, 2, 3> h;
  Eigen::Vector2d dm, d;
  Eigen::Matrix2d r;
};

TextbookModel textbook_model() {
  TextbookModel m;
  m.phi << 0.9, 0.1, 0.0, -0.05, 0.95, 0.02, 0.0, 0.1, 0.8;
  m.gamma = Eigen::Vector3d(0.0, 0.1, 0.5);
  m.x0 = Eigen::Vector3d(1.0, -1.0, 0.5);
  m.h << 1.0, 0.0, 0.5, 0.0, 1.0, -0.3;
  m.dm = Eigen::Vector2d(0.2, 0.0);
  m.d = Eigen::Vector2d(0.1, -0.4);
  m.q << 0.01, 0.002, 0.0, 0.002, 0.02, 0.0, 0.0, 0.0, 0.03;
  m.r << 0.3, 0.05, 0.05, 0.2;
  m.p0 = Eigen::Vector3d(2.0, 1.0, 0.5).asDiagonal();
  return m;
}

// What the textbook update gives besides the corrected x and P (NaN where there is no update).
struct TextbookUpdate {
  Eigen::Matrix<double, 3, 2> gain = Eigen::Matrix<double, 3, 2>::Constant(std::nan(""));
  double nis = std::nan("");
  double ll = std::nan("");
};

// The standard covariance form with an explicit inverse: x and P corrected in place.
TextbookUpdate textbook_update(const TextbookModel& m, const Eigen::Vector2d& y, double u,
                               Eigen::Vector3d& x, Eigen::Matrix3d& p) {
  TextbookUpdate out;
  const Eigen::Vector2d e = y - (m.h * x + m.dm * u + m.d);
  const Eigen::Matrix2d s = m.h * p * m.h.transpose() + m.r;
  out.gain = p * m.h.transpose() * s.inverse();
  x = x + out.gain * e;
  p = (Eigen::Matrix3d::Identity() - out.gain * m.h) * p;
  out.nis = e.dot(s.inverse() * e);
  // The Gaussian density of e ~ N(0, S) in closed form (explicit determinant).
  out.ll = -0.5 * (out.nis + std::log(s.determinant()) + 2.0 * std::log(2.0 * M_PI));
  return out;
}

// Row k of the columns "<name>.<i>" against x.
void expect_vector_row(const Table& out, const std::string& name, int k, const Eigen::Vector3d& x) {
  for (int i = 0; i < 3; ++i) {
    ASSERT_NEAR(out.at(name + "." + std::to_string(i))[k], x[i], 1e-9) << "k=" << k;
  }
}

// Row k of the columns "<name>.<i><j>" against p.
void expect_matrix_row(const Table& out, const std::string& name, int k, const Eigen::Matrix3d& p) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      ASSERT_NEAR(out.at(name + "." + std::to_string(i) + std::to_string(j))[k], p(i, j), 1e-9)
          << "k=" << k;
    }
  }
}

// Row k of the gain columns (row-major: K_ij at i·m + j): kg after an update, NaN without one.
void expect_gain_row(const Table& out, int k, const Eigen::Matrix<double, 3, 2>& kg, bool updated) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) {
      const double g = out.at("gain." + std::to_string(i * 2 + j))[k];
      if (updated) {
        ASSERT_NEAR(g, kg(i, j), 1e-9) << "K" << i << j << " k=" << k;
      } else {
        ASSERT_TRUE(std::isnan(g)) << "no update, no gain at k=" << k;
      }
    }
  }
}

TEST_F(KalmanFilterNodeTest, MatchesTextbookFilterForBothInputTimings) {
  std::vector<Eigen::Vector2d> ys;
  std::vector<double> us;
  std::vector<bool> valid;
  const int rows = 60;
  write_input(rows, ys, us, valid);
  const TextbookModel m = textbook_model();

  for (const std::string timing : {"previous", "current"}) {
    SCOPED_TRACE(timing);
    RunSummary summary;
    const Table out = run_to_table(
        pipeline(std::string(kModel) + "      input_timing: " + timing + "\n"), &summary);
    EXPECT_EQ(report_count(summary, "kf", "measurements_missing"),
              std::count(valid.begin(), valid.end(), false));
    ASSERT_EQ(out.rows(), static_cast<size_t>(rows));
    Eigen::Vector3d x = m.x0;
    Eigen::Matrix3d p = m.p0;
    for (int k = 0; k < rows; ++k) {
      if (k > 0) {
        const double u = timing == "previous" ? us[k - 1] : us[k];
        x = m.phi * x + m.gamma * u;
        p = m.phi * p * m.phi.transpose() + m.q;
      }
      // The textbook one-step prediction x[k|k−1] = Φ x + Γ u*, P[k|k−1] = Φ P Φᵀ + Q.
      ASSERT_NO_FATAL_FAILURE(expect_vector_row(out, "xp", k, x));
      ASSERT_NO_FATAL_FAILURE(expect_matrix_row(out, "pp", k, p));
      const TextbookUpdate update =
          valid[k] ? textbook_update(m, ys[k], us[k], x, p) : TextbookUpdate{};
      ASSERT_NO_FATAL_FAILURE(expect_gain_row(out, k, update.gain, valid[k]));
      if (valid[k]) {
        ASSERT_NEAR(out.at("ll")[k], update.ll, 1e-9) << k;
      } else {
        ASSERT_TRUE(std::isnan(out.at("ll")[k])) << "no update, no log-likelihood at k=" << k;
      }
      ASSERT_NO_FATAL_FAILURE(expect_vector_row(out, "state", k, x));
      ASSERT_NO_FATAL_FAILURE(expect_matrix_row(out, "covariance", k, p));
      if (valid[k]) {
        ASSERT_NEAR(out.at("nis")[k], update.nis, 1e-8 * std::max(1.0, update.nis)) << k;
      } else {
        ASSERT_TRUE(std::isnan(out.at("nis")[k])) << "no update, no NIS at k=" << k;
      }
    }
  }
}

TEST_F(KalmanFilterNodeTest, ContinuousFormIsDiscretisedExactly) {
  // Double integrator, T = 0.1 (from the stamps), Q_c = diag(0, q): Φ = [1 T; 0 1], Γ = [T²/2; T],
  // Q = q [T³/3 T²/2; T²/2 T]. With no measurement the covariance after one step is Φ P0 Φᵀ + Q.
  file("in.csv", "t,u,y1,y2\n0,1.0,,\n0.1,2.0,,\n0.2,0.0,,\n");
  const std::string yaml =
      "nodes:\n"
      "  src: {type: csv_source, params: {path: in.csv, outputs: {u: {type: 'vector<1>', "
      "columns: [u]}, y: {type: 'vector<1>', columns: [y1]}}}}\n"
      "  kf: {type: kalman_filter, params: {form: continuous, A: [[0, 1], [0, 0]], B: [[0], [1]],\n"
      "       C: [[1, 0]], Qc: [[0, 0], [0, 2.0]], R: [[1.0]], x0: [0, 0],\n"
      "       P0: [[1, 0], [0, 1]]}}\n" +
      out_csv_sink_yaml("state, covariance") +
      "connections: [src.u -> kf.u, src.y -> kf.y, kf.state -> out.state,\n"
      "              kf.covariance -> out.covariance]\n";
  const Table out = run_to_table(yaml);
  const double t = 0.1, qd = 2.0;
  Eigen::Matrix2d phi, q;
  phi << 1, t, 0, 1;
  q << t * t * t / 3, t * t / 2, t * t / 2, t;
  q *= qd;
  const Eigen::Vector2d gamma(t * t / 2, t);
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
  const double u[] = {1.0, 2.0, 0.0};
  for (int k = 0; k < 3; ++k) {
    if (k > 0) {
      x = phi * x + gamma * u[k - 1];
      p = phi * p * phi.transpose() + q;
    }
    EXPECT_NEAR(out.at("state.0")[k], x[0], 1e-14);
    EXPECT_NEAR(out.at("state.1")[k], x[1], 1e-14);
    EXPECT_NEAR(out.at("covariance.01")[k], p(0, 1), 1e-14);
    EXPECT_NEAR(out.at("covariance.11")[k], p(1, 1), 1e-14);
  }
}

TEST_F(KalmanFilterNodeTest, ConfigurationErrorsNameTheKey) {
  file("in.csv", "t,u,y1,y2\n0,1,1,1\n");
  auto expect_error = [&](const std::string& params, const std::string& key,
                          const std::string& what) {
    try {
      build_graph(pipeline(params), dir_.string());
      ADD_FAILURE() << "no error for " << params;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("test.yaml:"), std::string::npos) << msg;
      EXPECT_NE(msg.find(key), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  };
  const std::string base =
      "      Phi: [[1, 0], [0, 1]]\n      Gamma: [[0], [1]]\n      H: [[1, 0], [0, 1]]\n"
      "      R: [[1, 0], [0, 1]]\n";
  expect_error(base + "      Q: [[1, 2], [2, 1]]\n", "Q", "positive semi-definite");
  expect_error(base + "      Q: [[1, 0.5], [0, 1]]\n", "Q", "symmetric");
  expect_error(base + "      Q: [[1, 0], [0, 1]]\n      P0: [[1, 0], [0, -1]]\n", "P0",
               "positive semi-definite");
  expect_error(base + "      Q: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n", "Q", "2x2");
  expect_error(base + "      Q: [[1, 0], [0, 1]]\n      input_timing: later\n", "input_timing", "");
  expect_error(base + "      Q: [[1, 0], [0, 1]]\n      Qx: 3\n", "Qx", "unknown");
}

}  // namespace
}  // namespace fusegraph::math_test
