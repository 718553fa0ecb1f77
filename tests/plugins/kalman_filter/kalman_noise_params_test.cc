// kalman_filter's noise parameters at their edges (issue 15 item 1): Q, G with Q_w, Qc and P0
// positive semi-definite (0 and rank-deficient accepted), R positive definite, every check
// relative to the matrix's own scale; each refusal names the key. And the filter stays finite
// with Q = 0 and P0 = 0 (S = R, K = 0: the state stays at x0).
#include <Eigen/Dense>

#include "filter_test_util.hpp"
#include "fusegraph/math/covariance_check.hpp"

namespace fusegraph::math_test {
namespace {

class KalmanNoiseParamsTest : public TempDirTest {
 protected:
  void SetUp() override { file("in.csv", "t,y1,y2\n0,1,2\n0.1,1.5,2.5\n0.2,,\n0.3,0.5,1\n"); }

  // Two states (a constant-velocity pair with T = 0.1), two measurements, no input.
  static std::string pipeline(const std::string& params, const std::string& form = "discrete") {
    std::string model =
        form == "discrete"
            ? "      Phi: [[1, 0.1], [0, 1]]\n      H: [[1, 0], [0, 1]]\n"
            : "      form: continuous\n      A: [[0, 1], [0, 0]]\n      C: [[1, 0], [0, 1]]\n";
    return "nodes:\n"
           "  src: {type: csv_source, params: {path: in.csv, outputs: {y: {type: 'vector<2>', "
           "columns: [y1, y2]}}}}\n"
           "  kf:\n    type: kalman_filter\n    params:\n" +
           model + params +
           "  out: {type: csv_sink, params: {path: out.csv, inputs: [state, covariance, nis, "
           "log_likelihood]}}\n"
           "connections:\n"
           "  - src.y -> kf.y\n"
           "  - kf.state -> out.state\n  - kf.covariance -> out.covariance\n"
           "  - kf.nis -> out.nis\n  - kf.log_likelihood -> out.log_likelihood\n";
  }

  // Builds and runs; every output must be finite where valid.
  Table run(const std::string& params, const std::string& form = "discrete") {
    return run_to_table(pipeline(params, form));
  }

  void expect_error(const std::string& params, const std::string& key, const std::string& what,
                    const std::string& form = "discrete") {
    SCOPED_TRACE(params);
    try {
      build_graph(pipeline(params, form), dir_.string());
      ADD_FAILURE() << "no error for\n" << params;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(key + ": "), std::string::npos) << msg;  // "file:line: …key: why"
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  }
};

const std::string kR = "      R: [[1, 0], [0, 1]]\n";
const std::string kQ = "      Q: [[1, 0], [0, 1]]\n";

TEST_F(KalmanNoiseParamsTest, ProcessNoiseAndPriorAcceptSemiDefiniteAtAnyScale) {
  for (const std::string key : {"Q", "P0"}) {
    SCOPED_TRACE(key);
    const std::string other = key == "Q" ? "      P0: [[1, 0], [0, 1]]\n" : kQ;
    for (const std::string m :
         {"[[0, 0], [0, 0]]", "[[2e-12, 1e-12], [1e-12, 2e-12]]", "[[1e-10, 0], [0, 1e-10]]",
          "[[1, 1], [1, 1]]",                   // rank 1
          "[[2.5e-5, 5e-4], [5e-4, 1e-2]]"}) {  // σ²·G·Gᵀ, G = [T²/2, T], T = 0.1
      const Table out = run(kR + other + "      " + key + ": " + m + "\n");
      ASSERT_EQ(out.rows(), 4u) << m;
      for (const auto& [name, col] : out.columns) {
        for (size_t k = 0; k < col.size(); ++k) {
          if (k == 2) continue;  // no measurement: NIS and the log-likelihood are invalid
          ASSERT_TRUE(std::isfinite(col[k])) << m << " " << name << " k=" << k;
        }
      }
    }
  }
}

TEST_F(KalmanNoiseParamsTest, ProcessNoiseAndPriorRefusalsNameTheKey) {
  for (const std::string key : {"Q", "P0"}) {
    SCOPED_TRACE(key);
    const std::string other = key == "Q" ? "" : kQ;
    const std::string pre = kR + other + "      " + key + ": ";
    // Not symmetric at the 1e-12 scale (the old absolute 1e-9 floor let this through).
    expect_error(pre + "[[1e-12, 5e-13], [0, 1e-12]]\n", key, "is not symmetric");
    expect_error(pre + "[[1, 0.5], [0, 1]]\n", key, "is not symmetric");
    expect_error(pre + "[[1, 2], [2, 1]]\n", key, "not positive semi-definite");
    expect_error(pre + "[[1e-12, 2e-12], [2e-12, 1e-12]]\n", key, "not positive semi-definite");
    expect_error(pre + "[[nan, 0], [0, 1]]\n", key, "non-finite");
    expect_error(pre + "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n", key, "2x2");
  }
}

TEST_F(KalmanNoiseParamsTest, MeasurementNoiseMustBeDefiniteRelativeToItsScale) {
  for (const std::string r : {"[[1e-12, 0], [0, 1e-12]]", "[[1e-300, 0], [0, 1e-300]]",
                              "[[4e4, 0], [0, 1e-6]]"}) {  // condition 4e10 < 1e12
    EXPECT_NO_THROW(build_graph(pipeline(kQ + "      R: " + r + "\n"), dir_.string())) << r;
  }
  const std::string pre = kQ + "      R: ";
  expect_error(pre + "[[0, 0], [0, 0]]\n", "R", "not positive definite");
  expect_error(pre + "[[1, 1], [1, 1]]\n", "R", "not positive definite");      // rank 1
  expect_error(pre + "[[1, 0], [0, 1e-13]]\n", "R", "not positive definite");  // cond 1e13
  expect_error(pre + "[[1e-12, 5e-13], [0, 1e-12]]\n", "R", "is not symmetric");
  expect_error(pre + "[[1, 0], [0, nan]]\n", "R", "non-finite");
  expect_error(pre + "[[1, 0], [0, -1]]\n", "R", "not positive definite");
}

TEST_F(KalmanNoiseParamsTest, NoiseInputFormEqualsTheProductQ) {
  // Q = G Q_w Gᵀ with the rank-1 white-acceleration G = [T²/2, T] (σ_a² = 4): the run must equal
  // the one with that Q written out.
  const Table a = run(kR + "      G: [[0.005], [0.1]]\n      Q_w: [[4]]\n");
  const Table b = run(kR + "      Q: [[1e-4, 2e-3], [2e-3, 0.04]]\n");
  for (const auto& [name, col] : a.columns)
    for (size_t k = 0; k < col.size(); ++k) {
      if (std::isnan(col[k])) {
        EXPECT_TRUE(std::isnan(b.at(name)[k])) << name;
      } else {
        EXPECT_NEAR(col[k], b.at(name)[k], 1e-12) << name << " k=" << k;
      }
    }
  const std::string g = "      G: [[0.005, 0], [0.1, 1]]\n";
  expect_error(kR + g + "      Q_w: [[1, 0.5], [0, 1]]\n", "Q_w", "is not symmetric");
  expect_error(kR + g + "      Q_w: [[1, 0], [0, -1]]\n", "Q_w", "not positive semi-definite");
  expect_error(kR + g + "      Q_w: [[1, 0], [0, nan]]\n", "Q_w", "non-finite");
  expect_error(kR + g + "      Q_w: [[1]]\n", "Q_w", "2x2");
  expect_error(kR + g + "      Q_w: [[0, 0], [0, 0]]\n" + kQ, "G", "not both");
  expect_error(kR + g, "Q_w", "missing");
}

TEST_F(KalmanNoiseParamsTest, ContinuousDensityIsSemiDefiniteRelativeToItsScale) {
  EXPECT_NO_THROW(
      build_graph(pipeline(kR + "      Qc: [[0, 0], [0, 0]]\n", "continuous"), dir_.string()));
  EXPECT_NO_THROW(
      build_graph(pipeline(kR + "      Qc: [[0, 0], [0, 1e-14]]\n", "continuous"), dir_.string()));
  expect_error(kR + "      Qc: [[1e-12, 5e-13], [0, 1e-12]]\n", "Qc", "is not symmetric",
               "continuous");
  expect_error(kR + "      Qc: [[0, 0], [0, -1e-14]]\n", "Qc", "not positive semi-definite",
               "continuous");
  expect_error(kR + "      Qc: [[nan, 0], [0, 1]]\n", "Qc", "non-finite", "continuous");
}

TEST_F(KalmanNoiseParamsTest, ZeroProcessNoiseAndZeroPriorStayAtThePrior) {
  // P0 = 0, Q = 0: S = R, K = 0, so x stays x0 exactly and P stays 0; NIS and the log-likelihood
  // are those of the innovation y − H x0 under N(0, R).
  const Table out = run(kR + "      Q: 0\n      P0: 0\n      x0: [3, -1]\n");
  ASSERT_EQ(out.rows(), 4u);
  const Eigen::Vector2d x0(3, -1);
  const double ys[4][2] = {{1, 2}, {1.5, 2.5}, {NAN, NAN}, {0.5, 1}};
  Eigen::Vector2d x = x0;
  for (size_t k = 0; k < 4; ++k) {
    if (k > 0) x = Eigen::Vector2d(x[0] + 0.1 * x[1], x[1]);  // Φ x, no noise
    EXPECT_DOUBLE_EQ(out.at("state.0")[k], x[0]) << k;
    EXPECT_DOUBLE_EQ(out.at("state.1")[k], x[1]) << k;
    for (const char* c : {"covariance.00", "covariance.01", "covariance.11"})
      EXPECT_EQ(out.at(c)[k], 0.0) << c << " k=" << k;
    if (k == 2) continue;
    const Eigen::Vector2d e = Eigen::Vector2d(ys[k][0], ys[k][1]) - x;
    EXPECT_NEAR(out.at("nis")[k], e.squaredNorm(), 1e-12);
    EXPECT_NEAR(out.at("log_likelihood")[k], -0.5 * (e.squaredNorm() + 2 * std::log(2 * M_PI)),
                1e-12);
  }
}

TEST(CovarianceCheck, RelativeToScaleAndNamesTheProblem) {
  using kalman::covariance_problem;
  using kalman::Definiteness;
  const Eigen::Matrix2d i = Eigen::Matrix2d::Identity();
  for (double s : {1e-300, 1e-12, 1.0, 1e12, 1e300}) {
    EXPECT_EQ(covariance_problem(s * i, Definiteness::kDefinite), "") << s;
    EXPECT_EQ(covariance_problem(s * i, Definiteness::kSemidefinite), "") << s;
  }
  EXPECT_EQ(covariance_problem(Eigen::Matrix2d::Zero(), Definiteness::kSemidefinite), "");
  EXPECT_NE(covariance_problem(Eigen::Matrix2d::Zero(), Definiteness::kDefinite), "");
  Eigen::Matrix2d a;
  a << 1e-300, 1e-301, 0, 1e-300;  // asymmetric at its own scale
  EXPECT_NE(covariance_problem(a, Definiteness::kSemidefinite).find("symmetric"),
            std::string::npos);
  EXPECT_NE(covariance_problem(Eigen::MatrixXd(2, 3), Definiteness::kSemidefinite), "");
}

}  // namespace
}  // namespace fusegraph::math_test
