#include "fusegraph/sim/imu_synthesizer.hpp"

#include <cmath>
#include <stdexcept>

#include "fusegraph/sim/signals.hpp"

namespace fusegraph::sim {

Eigen::MatrixXd ChannelSet::layout_matrix() const {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(size(), 3);
  for (int j = 0; j < size(); ++j) m(j, axis[static_cast<std::size_t>(j)]) = 1.0;
  return m;
}

double ChannelSet::to_raw(int j, double si, double temperature, double reference) const {
  return gain(j) * si + offset(j) + thermal(j) * (temperature - reference);  // ALGORITHM §2.1
}

double ChannelSet::to_si(int j, double raw, double temperature, double reference) const {
  return (raw - offset(j) - thermal(j) * (temperature - reference)) / gain(j);  // ALGORITHM §2.2
}

ChannelModel ChannelModel::triad() {
  ChannelModel m;
  m.layout = "triad";
  auto si = [](std::vector<std::string> names, std::string unit) {
    ChannelSet c;
    c.names = std::move(names);
    c.axis = {0, 1, 2};
    c.gain = Eigen::Vector3d::Ones();
    c.offset = Eigen::Vector3d::Zero();
    c.thermal = Eigen::Vector3d::Zero();
    c.raw_unit = std::move(unit);
    return c;
  };
  m.gyro = si({"gx", "gy", "gz"}, "rad/s");
  m.accel = si({"ax", "ay", "az"}, "m/s^2");
  return m;
}

ChannelModel ChannelModel::seed4() {
  ChannelModel m;
  m.layout = "seed4";
  // Two dual-axis chips per sensor type: chip 1 measures body (1, 2), chip 2 body (1, 3).
  m.accel.names = {"a1x", "a2x", "a1y", "a2y"};
  m.accel.axis = {0, 0, 1, 2};
  m.accel.gain = Eigen::Vector4d(0.1020, 0.0985, 0.1010, 0.0995);      // V/(m/s²), ≈ 1 V/g
  m.accel.offset = Eigen::Vector4d(2.500, 2.480, 2.515, 2.493);        // V
  m.accel.thermal = Eigen::Vector4d(1.2e-3, -0.8e-3, 0.9e-3, 1.5e-3);  // V/°C
  m.accel.raw_unit = "V";
  m.gyro.names = {"g1x", "g2x", "g1y", "g2y"};
  m.gyro.axis = {0, 0, 1, 2};
  m.gyro.gain = Eigen::Vector4d(0.573, 0.560, 0.585, 0.577);    // V/(rad/s), ≈ 10 mV/(°/s)
  m.gyro.offset = Eigen::Vector4d(1.350, 1.365, 1.342, 1.358);  // V
  m.gyro.thermal = Eigen::Vector4d(4e-4, -3e-4, 2e-4, 5e-4);    // V/°C
  m.gyro.raw_unit = "V";
  return m;
}

ImuSynthesizer::ImuSynthesizer(const Trajectory& trajectory, const ImuErrorConfig& errors,
                               const ChannelModel& channels, std::uint64_t seed)
    : trajectory_(trajectory),
      errors_(errors),
      channels_(channels),
      noise_rng_(make_stream(seed, 1)),
      walk_rng_(make_stream(seed, 2)),
      jump_rng_(make_stream(seed, 3)),
      markov_rng_(make_stream(seed, 4)) {
  if (!(errors.sample_rate > 0.0)) throw std::invalid_argument("sample_rate must be > 0");
  count_ = std::llround(trajectory.duration() * errors.sample_rate);
  if (!(errors.gyro_markov_tau > 0.0)) throw std::invalid_argument("gyro_markov_tau must be > 0");
  for (int i = 0; i < 3; ++i)
    bias_markov_(i) = errors.gyro_markov_std * markov_normal_(markov_rng_);
  for (const ChannelSet* c : {&channels.gyro, &channels.accel}) {
    if (c->size() == 0 || c->gain.size() != c->size() || c->offset.size() != c->size() ||
        c->thermal.size() != c->size() || static_cast<int>(c->axis.size()) != c->size()) {
      throw std::invalid_argument(
          "channel model: names, axis, gain, offset, thermal differ in size");
    }
    for (int j = 0; j < c->size(); ++j) {
      if (c->gain(j) == 0.0) throw std::invalid_argument("channel model: a gain is zero");
    }
  }
}

bool ImuSynthesizer::next(ImuSample& out) {
  if (k_ >= count_) return false;
  const double dt = 1.0 / errors_.sample_rate;
  const double t = static_cast<double>(k_) * dt;
  out.index = k_;
  out.t = t;
  out.orientation = trajectory_.orientation(t);
  out.body_rate = trajectory_.body_rate(t);
  out.quasi_static = trajectory_.quasi_static(t);
  out.temperature = trajectory_.temperature(t);
  // f_b = Rᵀ·(a_world + [0, 0, g]) (ALGORITHM §1.3, project convention).
  const Eigen::Vector3d a_world =
      trajectory_.world_acceleration(t) + Eigen::Vector3d(0.0, 0.0, errors_.gravity);
  out.specific_force = out.orientation.conjugate() * a_world;

  // Non-stationary perturbation Δ (§6.4): jumps only while moving, a Poisson process.
  const bool dynamic = !out.quasi_static;
  if (jump_uniform_(jump_rng_) < errors_.bias_jump_rate * dt && dynamic) {
    for (int i = 0; i < 3; ++i) bias_jumps_(i) += errors_.bias_jump_std * jump_normal_(jump_rng_);
  }
  const double reference = channels_.reference_temperature;
  out.gyro_bias = errors_.gyro_bias_initial + bias_walk_ + bias_markov_ + bias_jumps_ +
                  errors_.gyro_bias_thermal * (out.temperature - reference);

  // §8.1: noise std × (1 + ρ) in dynamic phases.
  const double inflation = dynamic ? 1.0 + errors_.nonstationary_gain : 1.0;
  const Eigen::Vector3d gyro_si = out.body_rate + out.gyro_bias;
  const ChannelSet& g = channels_.gyro;
  const ChannelSet& a = channels_.accel;
  if (out.gyro_raw.size() != g.size()) out.gyro_raw.resize(g.size());
  if (out.accel_raw.size() != a.size()) out.accel_raw.resize(a.size());
  for (int j = 0; j < g.size(); ++j) {
    const double c = gyro_si(g.axis[static_cast<std::size_t>(j)]) +
                     errors_.gyro_noise_std * inflation * noise_normal_(noise_rng_);
    out.gyro_raw(j) = g.to_raw(j, c, out.temperature, reference);
  }
  for (int j = 0; j < a.size(); ++j) {
    const double c = out.specific_force(a.axis[static_cast<std::size_t>(j)]) +
                     errors_.accel_noise_std * inflation * noise_normal_(noise_rng_);
    out.accel_raw(j) = a.to_raw(j, c, out.temperature, reference);
  }

  // Bias random walk to the next sample: b_rw(t + T_m) = b_rw(t) + σ_rw·√T_m·n.
  const double step = errors_.gyro_bias_random_walk * std::sqrt(dt);
  for (int i = 0; i < 3; ++i) bias_walk_(i) += step * walk_normal_(walk_rng_);
  const double phi = std::exp(-dt / errors_.gyro_markov_tau);
  const double drive = errors_.gyro_markov_std * std::sqrt(1.0 - phi * phi);
  for (int i = 0; i < 3; ++i) {
    bias_markov_(i) = phi * bias_markov_(i) + drive * markov_normal_(markov_rng_);
  }
  ++k_;
  return true;
}

}  // namespace fusegraph::sim
