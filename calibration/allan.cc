// Noise identification from the overlapping Allan deviation, ALGORITHM §3.5.
#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "fusegraph/calibration/calibration.hpp"

namespace fusegraph::calib {

std::vector<AllanPoint> overlapping_allan_deviation(const std::vector<double>& x, double rate,
                                                    int per_decade) {
  const std::size_t n = x.size();
  std::vector<AllanPoint> out;
  if (n < 3 || !(rate > 0.0)) return out;
  const double tau0 = 1.0 / rate;
  // θ_k = τ0 Σ_{i<k} x_i (integrated signal), in long double for long logs.
  std::vector<long double> theta(n + 1, 0.0L);
  for (std::size_t i = 0; i < n; ++i)
    theta[i + 1] = theta[i] + static_cast<long double>(x[i]) * tau0;
  const std::size_t max_m = (n - 1) / 2;
  std::size_t last = 0;
  for (int e = 0;; ++e) {
    const auto m = static_cast<std::size_t>(std::floor(std::pow(10.0, e / double(per_decade))));
    if (m > max_m) break;
    if (m == last) continue;
    last = m;
    // σ²(mτ0) = Σ (θ_{k+2m} − 2θ_{k+m} + θ_k)² / (2 (mτ0)² (N − 2m)), N = n + 1 points of θ.
    const std::size_t count = n + 1 - 2 * m;
    long double sum = 0.0L;
    for (std::size_t k = 0; k < count; ++k) {
      const long double d = theta[k + 2 * m] - 2.0L * theta[k + m] + theta[k];
      sum += d * d;
    }
    const double tau = static_cast<double>(m) * tau0;
    const double avar = static_cast<double>(sum / (2.0L * tau * tau * count));
    out.push_back({tau, std::sqrt(avar), count});
  }
  return out;
}

AllanFit fit_allan(const std::vector<AllanPoint>& curve) {
  // Linear in (N², B'², K²) with basis (1/τ, 1, τ/3); the relative error of an AVAR point is
  // about 1/√(clusters per τ), so each equation is divided by σ²(τ) and weighted by that.
  const double flicker = 2.0 * std::log(2.0) / std::numbers::pi;  // σ² plateau = (2 ln2/π) B²
  const int rows = static_cast<int>(curve.size());
  Eigen::MatrixXd a(rows, 3);
  Eigen::VectorXd y(rows);
  for (int i = 0; i < rows; ++i) {
    const AllanPoint& p = curve[static_cast<std::size_t>(i)];
    const double avar = p.adev * p.adev;
    const double independent =
        std::max(1.0, static_cast<double>(p.clusters) * (curve[0].tau / p.tau));
    const double w = std::sqrt(independent) / std::max(avar, 1e-300);
    a(i, 0) = w / p.tau;
    a(i, 1) = w * flicker;
    a(i, 2) = w * p.tau / 3.0;
    y[i] = w * avar;
  }
  // Non-negative least squares over 3 unknowns: the best feasible fit over all 7 supports.
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_rss = y.squaredNorm();
  for (int mask = 1; mask < 8; ++mask) {
    std::vector<int> cols;
    for (int c = 0; c < 3; ++c)
      if (mask & (1 << c)) cols.push_back(c);
    Eigen::MatrixXd sub(rows, static_cast<int>(cols.size()));
    for (std::size_t c = 0; c < cols.size(); ++c) sub.col(static_cast<int>(c)) = a.col(cols[c]);
    const Eigen::VectorXd s = sub.colPivHouseholderQr().solve(y);
    if ((s.array() < 0.0).any()) continue;
    const double rss = (sub * s - y).squaredNorm();
    if (rss < best_rss) {
      best_rss = rss;
      best.setZero();
      for (std::size_t c = 0; c < cols.size(); ++c) best[cols[c]] = s[static_cast<int>(c)];
    }
  }
  return {std::sqrt(best[0]), std::sqrt(best[1]), std::sqrt(best[2])};
}

ImuNoise identify_noise(const ImuLog& log, const ImuCalibration& cal) {
  ImuNoise noise;
  noise.imu = cal.imu;
  noise.sources = log.sources;
  noise.sample_rate = log.sample_rate;
  auto sensor_fit = [&](const std::vector<std::vector<double>>& raw,
                        const ImuSensorCalibration& s) {
    AllanFit rms;
    const double channels = static_cast<double>(raw.size());
    for (std::size_t j = 0; j < raw.size(); ++j) {
      std::vector<double> x(log.size());
      for (std::size_t i = 0; i < log.size(); ++i) {  // ALGORITHM §2.2
        x[i] = calibrate_channel(s.channels[j], raw[j][i], log.temperature_at(i),
                                 cal.temperature_reference);
      }
      const AllanFit f = fit_allan(overlapping_allan_deviation(x, log.sample_rate));
      rms.white += f.white * f.white / channels;
      rms.bias_instability += f.bias_instability * f.bias_instability / channels;
      rms.random_walk += f.random_walk * f.random_walk / channels;
    }
    return AllanFit{std::sqrt(rms.white), std::sqrt(rms.bias_instability),
                    std::sqrt(rms.random_walk)};
  };
  if (!log.accel.empty() && cal.accelerometer.channels.size() == log.accel.size()) {
    const AllanFit f = sensor_fit(log.accel, cal.accelerometer);
    noise.accelerometer = ImuNoise::Accelerometer{f.white, f.white * std::sqrt(log.sample_rate),
                                                  f.bias_instability, f.random_walk};
  }
  if (!log.gyro.empty() && cal.gyroscope.channels.size() == log.gyro.size()) {
    const AllanFit f = sensor_fit(log.gyro, cal.gyroscope);
    noise.gyroscope =
        ImuNoise::Gyroscope{f.white, f.white * std::sqrt(log.sample_rate), f.bias_instability,
                            f.random_walk, f.random_walk * f.random_walk};
  }
  if (!noise.accelerometer && !noise.gyroscope) {
    throw CalibrationError("noise: the calibration does not match the log's channels");
  }
  return noise;
}

}  // namespace fusegraph::calib
