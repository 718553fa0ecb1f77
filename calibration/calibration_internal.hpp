// Internal helpers shared by the accelerometer and gyroscope solvers (Ceres appears only in the
// .cc files that include this).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "fusegraph/calibration/calibration.hpp"

namespace ceres {
class Problem;
}

namespace fusegraph::calib {

/// How raw channels map onto body axes (ALGORITHM §2.1: c = M·x, one body axis per channel).
struct ChannelLayout {
  std::vector<double> sign;  // per channel, from the nominal gain (+1 if none)
  Eigen::Vector3d axis_sign = Eigen::Vector3d::Ones();
  std::vector<std::array<int, 3>> combos;  // every choice of one channel per axis
  std::vector<std::pair<int, int>> pairs;  // (first channel of an axis, another channel)
  std::vector<std::vector<int>> by_axis;   // channels of each axis
  std::size_t residuals_per_pose() const { return combos.size() + pairs.size(); }
};

/// Checks axes (0..2, each axis covered, one sign per axis). `what` names the sensor in errors.
ChannelLayout make_layout(const std::vector<int>& axes, const std::vector<double>& nominal,
                          const std::string& what);

/// Whether β can be identified: mode on → yes (error if the spread is zero), off → no, auto →
/// spread of the pose temperatures ≥ min_spread.
bool thermal_identifiable(const std::vector<StaticPose>& poses, ThermalMode mode, double min_spread,
                          const std::string& what);

/// Number of static orientations at least 20° apart, from the initial parameter guess.
std::size_t count_distinct_directions(const std::vector<StaticPose>& poses,
                                      const ChannelLayout& layout,
                                      const std::vector<std::array<double, 3>>& params,
                                      double t_ref);

struct SolveStats {
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
};
/// Levenberg–Marquardt, DENSE_QR, quiet.
SolveStats solve(ceres::Problem& problem);

/// A parameter block and, per column of its tangent space in Ceres, which of its parameters
/// that column is (a SubsetManifold holding β leaves [k, α] of [k, α, β]).
struct BlockColumns {
  double* block = nullptr;
  std::vector<int> index;
};

/// The covariance of the fitted parameters (README "Standard deviations"), from the Jacobian
/// of the solved problem (loss applied, as the solver saw it): C = t² · s² · (JᵀJ)⁻¹, with
/// the a-posteriori variance factor s² = Σ ρ(r²) / ν over ν = `equations` − parameters
/// independent residual components, and t = √(ν/(ν − 2)) the ratio of the Student-t posterior's
/// standard deviation to its scale (s is estimated from ν residuals, ALGORITHM §3.3/§3.4 [E]).
/// With ν ≤ 2 the scale cannot be estimated: s² = 1, the residuals' a-priori σ. Directions the
/// data does not determine (eigenvalues of the scaled JᵀJ below 1e-12 of the largest) get no
/// variance and their parameters are flagged.
struct Uncertainty {
  Eigen::MatrixXd covariance;                 // tangent columns of all blocks, in order
  std::vector<std::vector<double>> stddev;    // [block][parameter], 0 where held
  std::vector<std::vector<bool>> determined;  // [block][parameter]
  FitStatistics stats;
};
/// `prior_variance` (may be empty): the variance of each residual (rows in the order the
/// residual blocks were added, in residual units) that the measured white noise alone gives.
/// The σ of a parameter is then never below its propagation H⁻¹·JᵀVJ·H⁻¹ (H = JᵀJ): the
/// a-posteriori s² of the chosen fit is biased low by the threshold search of ALGORITHM §3.2
/// (it keeps the m whose residuals came out smallest), the noise is not.
Uncertainty estimate_uncertainty(ceres::Problem& problem, const std::vector<BlockColumns>& blocks,
                                 double equations, const std::vector<double>& prior_variance = {});

/// λ_max / λ_min of a symmetric positive semi-definite matrix (+inf when singular).
double condition_number(const Eigen::MatrixXd& symmetric);

/// calibrate_imu's choice of a set of optional terms from the fits without and with them
/// (model_selection.cc, README "Model selection"). `full` is null when the larger model could
/// not be fitted (`why` says why), or when the job forced the mode.
ModelDecision decide_terms(const std::string& terms, Choice mode, const FitStatistics& simple,
                           const FitStatistics* full, bool full_identified, const std::string& why,
                           double alpha);

/// The report's warnings about weakly determined gains of `sensor` ("accelerometer",
/// "gyroscope"): relative σ above `limit` or not determined at all, with what to record.
void weak_gain_warnings(const char* sensor, const ImuSensorCalibration& s,
                        const FitStatistics& stats, double limit,
                        std::vector<std::string>& warnings);

struct RobustFit {
  Eigen::VectorXd x;
  Eigen::MatrixXd normal_inverse;  // (AᵀWA)⁻¹
  double residual_variance = 0.0;  // Σ w r² / (n − p)
};

/// Linear least squares y ≈ A x with Huber weights, by iteratively reweighted LS (issue 16): an
/// interval whose mean is off (a motion the detector missed, a bump) weighs as k·s/|r| instead
/// of fully, s the residuals' scale from their median absolute deviation. Plain LS when every
/// residual is within k·s, which is the case for a clean session.
RobustFit huber_fit(const Eigen::MatrixXd& a, const Eigen::VectorXd& y);

/// Standard deviation of `values`.
double spread_std(const std::vector<double>& values);

}  // namespace fusegraph::calib
