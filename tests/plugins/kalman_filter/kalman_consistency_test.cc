// Statistical properties of kalman_filter and kalman_smoother on a simulated linear-Gaussian
// system whose model they know exactly: a constant-velocity target, T = 0.1 s, white
// acceleration σ_a = 1 m/s² through G = [T²/2, T]ᵀ (so Q = σ_a² G Gᵀ has rank 1), position
// measured with σ = 0.5 m, every 7th measurement missing; 20000 steps, fixed seed.
//  - RTS: P[k|N] ⪯ P[k|k] in the Loewner order at every k (eigenvalues of the difference ≥ 0),
//    equal at k = N−1, and the smoother's squared error is below the filter's.
//  - Consistency (Bar-Shalom, Li & Kirubarajan 2001, §5.4): the NEES eᵀP⁻¹e of a consistent
//    estimator is χ²(n). Samples 100 steps apart (the error correlation decays within ~20 steps
//    here) are taken as independent, so their sum over M samples is χ²(nM); its mean must lie in
//    the two-sided 99 % interval (Wilson–Hilferty approximation of the χ² quantiles).
#include <Eigen/Dense>
#include <random>

#include "filter_test_util.hpp"

namespace fusegraph::math_test {
namespace {

// χ²_p(ν) by Wilson & Hilferty (1931): ν (1 − 2/(9ν) + z_p √(2/(9ν)))³, good to ~1e-3 at ν = 400.
double chi2_quantile(double nu, double z) {
  const double a = 2.0 / (9.0 * nu);
  const double c = 1.0 - a + z * std::sqrt(a);
  return nu * c * c * c;
}

constexpr int kSteps = 20000;
constexpr double kT = 0.1, kSigmaA = 1.0, kSigmaY = 0.5;

// The target's true states and its position measurements (every 7th missing) as CSV rows t, y.
struct SimulatedTarget {
  std::vector<Eigen::Vector2d> truth;
  std::string csv;
};

SimulatedTarget simulate_target() {
  Eigen::Matrix2d phi;
  phi << 1, kT, 0, 1;
  const Eigen::Vector2d g(kT * kT / 2, kT);
  std::mt19937_64 rng(20261216);
  std::normal_distribution<double> normal(0.0, 1.0);
  // x[0] ~ N(x0 = 0, P0 = I), as the filter is told.
  SimulatedTarget target;
  target.truth.resize(kSteps);
  target.truth[0] = Eigen::Vector2d(normal(rng), normal(rng));
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,y\n";
  for (int k = 0; k < kSteps; ++k) {
    if (k > 0) target.truth[k] = phi * target.truth[k - 1] + g * (kSigmaA * normal(rng));
    const double y = target.truth[k][0] + kSigmaY * normal(rng);
    csv << kT * k << ",";
    if (k % 7 != 3) csv << y;
    csv << "\n";
  }
  target.csv = csv.str();
  return target;
}

// kalman_filter (xf, pf) and kalman_smoother (xs, ps) side by side on in.csv, told the model.
std::string filter_and_smoother_pipeline() {
  const std::string model =
      "{Phi: [[1, 0.1], [0, 1]], H: [[1, 0]], G: [[0.005], [0.1]], Q_w: [[1.0]], R: [[0.25]], "
      "x0: [0, 0], P0: [[1, 0], [0, 1]]}";
  return "nodes:\n"
         "  src: {type: csv_source, params: {path: in.csv, outputs: {y: {type: 'vector<1>', "
         "columns: [y]}}}}\n"
         "  kf: {type: kalman_filter, params: " +
         model +
         "}\n"
         "  ks: {type: kalman_smoother, params: " +
         model + "}\n" + out_csv_sink_yaml("xf, pf, xs, ps") +
         "connections: [src.y -> kf.y, src.y -> ks.y, kf.state -> out.xf, kf.covariance -> "
         "out.pf,\n"
         "              ks.state -> out.xs, ks.covariance -> out.ps]\n";
}

Eigen::Vector2d vec(const Table& out, const std::string& name, int k) {
  return Eigen::Vector2d(out.at(name + ".0")[k], out.at(name + ".1")[k]);
}

Eigen::Matrix2d mat(const Table& out, const std::string& name, int k) {
  Eigen::Matrix2d m;
  m << out.at(name + ".00")[k], out.at(name + ".01")[k], out.at(name + ".10")[k],
      out.at(name + ".11")[k];
  return m;
}

// The filter's and the smoother's errors against the truth over the run.
struct ErrorStatistics {
  double worst_order = 0.0;           // the most negative eigenvalue of P[k|k] − P[k|N], relative
  double nees_f = 0.0, nees_s = 0.0;  // NEES summed over `samples` samples 100 steps apart
  Eigen::Vector2d sq_f = Eigen::Vector2d::Zero(), sq_s = Eigen::Vector2d::Zero();  // Σ e²
  int samples = 0;
};

ErrorStatistics error_statistics(const Table& out, const std::vector<Eigen::Vector2d>& truth) {
  ErrorStatistics e;
  for (int k = 0; k < kSteps; ++k) {
    const Eigen::Matrix2d pf = mat(out, "pf", k), ps = mat(out, "ps", k);
    // Loewner order: the smallest eigenvalue of P[k|k] − P[k|N], relative to P[k|k]'s scale.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(pf - ps);
    const double lo = es.eigenvalues().minCoeff() / pf.cwiseAbs().maxCoeff();
    e.worst_order = std::min(e.worst_order, lo);
    const Eigen::Vector2d ef = truth[k] - vec(out, "xf", k), esm = truth[k] - vec(out, "xs", k);
    e.sq_f += ef.cwiseAbs2();
    e.sq_s += esm.cwiseAbs2();
    if (k % 100 == 50) {
      e.nees_f += ef.dot(pf.ldlt().solve(ef));
      e.nees_s += esm.dot(ps.ldlt().solve(esm));
      ++e.samples;
    }
  }
  return e;
}

class KalmanConsistencyTest : public TempDirTest {};

TEST_F(KalmanConsistencyTest, SmootherIsTighterAndBothAreConsistent) {
  const SimulatedTarget target = simulate_target();
  file("in.csv", target.csv);
  const Table out = run_to_table(filter_and_smoother_pipeline());
  ASSERT_EQ(out.rows(), static_cast<size_t>(kSteps));
  const ErrorStatistics e = error_statistics(out, target.truth);

  EXPECT_GE(e.worst_order, -1e-12) << "P[k|N] ⪯ P[k|k] violated";
  EXPECT_TRUE(mat(out, "pf", kSteps - 1).isApprox(mat(out, "ps", kSteps - 1), 1e-14));
  EXPECT_LT(mat(out, "ps", 0).trace(),
            0.9 * mat(out, "pf", 0).trace());  // the future helps the start
  EXPECT_LT(e.sq_s[0], e.sq_f[0]);
  EXPECT_LT(e.sq_s[1], e.sq_f[1]);

  const double nu = 2.0 * e.samples;
  const double lo = chi2_quantile(nu, -2.5758) / e.samples;
  const double hi = chi2_quantile(nu, 2.5758) / e.samples;
  std::cout << "mean NEES over " << e.samples << " samples: filter " << e.nees_f / e.samples
            << ", smoother " << e.nees_s / e.samples << " (99 % interval [" << lo << ", " << hi
            << "]); RMS error filter " << (e.sq_f / kSteps).cwiseSqrt().transpose() << ", smoother "
            << (e.sq_s / kSteps).cwiseSqrt().transpose() << "\n";
  EXPECT_GT(e.nees_f / e.samples, lo);
  EXPECT_LT(e.nees_f / e.samples, hi);
  EXPECT_GT(e.nees_s / e.samples, lo);
  EXPECT_LT(e.nees_s / e.samples, hi);
}

}  // namespace
}  // namespace fusegraph::math_test
