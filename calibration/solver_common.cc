#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "calibration_internal.hpp"

namespace fusegraph::calib {

ChannelLayout make_layout(const std::vector<int>& axes, const std::vector<double>& nominal,
                          const std::string& what) {
  ChannelLayout l;
  l.by_axis.resize(3);
  if (!nominal.empty() && nominal.size() != axes.size()) {
    throw CalibrationError(what + ": " + std::to_string(nominal.size()) + " nominal gains for " +
                           std::to_string(axes.size()) + " channels");
  }
  for (std::size_t j = 0; j < axes.size(); ++j) {
    if (axes[j] < 0 || axes[j] > 2) {
      throw CalibrationError(what + ": channel " + std::to_string(j) + " has axis " +
                             std::to_string(axes[j]) + " (must be 0, 1 or 2)");
    }
    l.by_axis[static_cast<std::size_t>(axes[j])].push_back(static_cast<int>(j));
    l.sign.push_back(nominal.empty() || nominal[j] >= 0.0 ? 1.0 : -1.0);
  }
  for (int a = 0; a < 3; ++a) {
    const auto& chans = l.by_axis[static_cast<std::size_t>(a)];
    if (chans.empty()) {
      throw CalibrationError(what + ": no channel measures body axis " + std::to_string(a));
    }
    l.axis_sign[a] = l.sign[static_cast<std::size_t>(chans[0])];
    for (int c : chans) {
      if (l.sign[static_cast<std::size_t>(c)] != l.axis_sign[a]) {
        throw CalibrationError(what + ": the channels of body axis " + std::to_string(a) +
                               " have nominal gains of opposite sign");
      }
      if (c != chans[0]) l.pairs.emplace_back(chans[0], c);
    }
  }
  for (int x : l.by_axis[0])
    for (int y : l.by_axis[1])
      for (int z : l.by_axis[2]) l.combos.push_back({x, y, z});
  return l;
}

double spread_std(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double s2 = 0.0;
  for (double x : v) s2 += (x - mean) * (x - mean);
  return std::sqrt(s2 / static_cast<double>(v.size() - 1));
}

bool thermal_identifiable(const std::vector<StaticPose>& poses, ThermalMode mode, double min_spread,
                          const std::string& what) {
  if (mode == ThermalMode::kOff) return false;
  double lo = 1e300, hi = -1e300;
  for (const auto& p : poses) lo = std::min(lo, p.temperature), hi = std::max(hi, p.temperature);
  const double spread = poses.empty() ? 0.0 : hi - lo;
  if (mode == ThermalMode::kOn && !(spread > 0.0)) {
    throw CalibrationError(what +
                           ": thermal coefficients requested but the static intervals "
                           "all have the same temperature");
  }
  return mode == ThermalMode::kOn || spread >= min_spread;
}

std::size_t count_distinct_directions(const std::vector<StaticPose>& poses,
                                      const ChannelLayout& layout,
                                      const std::vector<std::array<double, 3>>& params,
                                      double t_ref) {
  std::vector<Eigen::Vector3d> dirs;
  const double cos_limit = std::cos(20.0 * std::numbers::pi / 180.0);
  for (const auto& p : poses) {
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a) {
      const auto j = static_cast<std::size_t>(layout.by_axis[static_cast<std::size_t>(a)][0]);
      v[a] = layout.sign[j] * (p.accel[j] - params[j][1] - params[j][2] * (p.temperature - t_ref)) /
             params[j][0];
    }
    if (v.norm() <= 0.0) continue;
    v.normalize();
    bool seen = false;
    for (const auto& d : dirs) seen = seen || d.dot(v) > cos_limit;
    if (!seen) dirs.push_back(v);
  }
  return dirs.size();
}

SolveStats solve(ceres::Problem& problem) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.minimizer_progress_to_stdout = false;
  options.logging_type = ceres::SILENT;
  options.max_num_iterations = 100;
  options.num_threads = 1;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  SolveStats s;
  s.final_cost = summary.final_cost;
  s.iterations = static_cast<int>(summary.iterations.size());
  s.converged = summary.termination_type == ceres::CONVERGENCE;
  if (!summary.IsSolutionUsable()) {
    throw CalibrationError("the solver failed: " + summary.message);
  }
  return s;
}

RobustFit huber_fit(const Eigen::MatrixXd& a, const Eigen::VectorXd& y) {
  constexpr double kHuber = 2.5;  // in units of the robust scale
  constexpr int kIterations = 20;
  const long n = a.rows();
  Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  RobustFit fit;
  for (int it = 0; it < kIterations; ++it) {
    const Eigen::MatrixXd atw = a.transpose() * w.asDiagonal();
    fit.normal_inverse = (atw * a).inverse();
    fit.x = fit.normal_inverse * (atw * y);
    const Eigen::VectorXd r = a * fit.x - y;
    std::vector<double> abs_r(r.data(), r.data() + n);
    for (double& v : abs_r) v = std::fabs(v);
    std::nth_element(abs_r.begin(), abs_r.begin() + n / 2, abs_r.end());
    const double scale = 1.4826 * abs_r[static_cast<std::size_t>(n / 2)];
    Eigen::VectorXd next = Eigen::VectorXd::Ones(n);
    if (scale > 0.0) {
      for (long i = 0; i < n; ++i) {
        const double limit = kHuber * scale;
        if (std::fabs(r[i]) > limit) next[i] = limit / std::fabs(r[i]);
      }
    }
    fit.residual_variance = r.cwiseProduct(w).dot(r) / static_cast<double>(n - a.cols());
    if ((next - w).cwiseAbs().maxCoeff() < 1e-6) break;
    w = next;
  }
  return fit;
}

}  // namespace fusegraph::calib
