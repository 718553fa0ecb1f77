#include "fusegraph/sim/scenario.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>

#include "fusegraph/config_tree.hpp"

namespace fusegraph::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

Eigen::VectorXd sized(const Params& p, std::string_view key, const Eigen::VectorXd& def,
                      std::string_view description, std::string_view unit, Check check = {}) {
  const std::vector<double> v = p.numbers(key, to_vector(def), description, check, unit);
  if (static_cast<Eigen::Index>(v.size()) != def.size()) {
    p.fail(key,
           "expected " + std::to_string(def.size()) + " values, got " + std::to_string(v.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void parse_channels(const Params& p, ChannelSet& c, std::string_view unit) {
  c.gain = sized(p, "gain", c.gain, "true gain k per channel (1x, 2x, 1y, 2y)",
                 std::string("V per ") + std::string(unit), Check::positive());
  c.offset = sized(p, "offset", c.offset, "true offset α per channel", "V");
  c.thermal = sized(p, "thermal", c.thermal, "true thermal coefficient β per channel", "V/°C");
}

void parse_walking(const Params& p, WalkingMotionConfig& w) {
  w.gait_period =
      p.number("gait_period", w.gait_period, "gait cycle period T_c", Check::positive(), "s");
  w.period_jitter = p.number("period_jitter", w.period_jitter,
                             "relative std of each cycle's period", Check::range(0.0, 0.5));
  w.quasi_static_fraction =
      p.number("quasi_static_fraction", w.quasi_static_fraction,
               "fraction λ_qs of each cycle that is quasi-static", Check::fraction());
  w.sway_roll = kDeg * p.number("sway_roll_deg", w.sway_roll / kDeg, "roll sway amplitude",
                                Check::nonnegative(), "deg");
  w.sway_pitch = kDeg * p.number("sway_pitch_deg", w.sway_pitch / kDeg, "pitch sway amplitude",
                                 Check::nonnegative(), "deg");
  w.slow_tilt =
      kDeg * p.number("slow_tilt_deg", w.slow_tilt / kDeg,
                      "amplitude of the slow roll/pitch components", Check::nonnegative(), "deg");
  w.slow_period = p.number("slow_period", w.slow_period, "period of the slow tilt components",
                           Check::positive(), "s");
  w.initial_yaw = kDeg * p.number("initial_yaw_deg", w.initial_yaw / kDeg, "mean heading",
                                  Check::range(-180.0, 180.0), "deg");
  w.yaw_amplitude = kDeg * p.number("yaw_amplitude_deg", w.yaw_amplitude / kDeg,
                                    "slow yaw sinusoid amplitude", Check::range(0.0, 170.0), "deg");
  w.yaw_period = p.number("yaw_period", w.yaw_period, "slow yaw period", Check::positive(), "s");
  w.gait_accel =
      p.number("gait_accel", w.gait_accel, "gait-harmonic acceleration amplitude in dynamic phases",
               Check::nonnegative(), "m/s²");
  w.dynamic_accel_std = p.number("dynamic_accel_std", w.dynamic_accel_std,
                                 "band-limited acceleration noise std in dynamic phases",
                                 Check::nonnegative(), "m/s²");
  const std::vector<double> band =
      p.numbers("dynamic_band", {w.dynamic_band_lo, w.dynamic_band_hi},
                "frequency band of the dynamic acceleration noise", Check::positive(), "Hz");
  if (band.size() != 2 || !(band[0] < band[1])) {
    p.fail("dynamic_band", "expected [low, high] with low < high");
  }
  w.dynamic_band_lo = band[0];
  w.dynamic_band_hi = band[1];
  w.transition = p.number("transition", w.transition,
                          "onset and offset time of the dynamic acceleration in each dynamic phase",
                          Check::positive(), "s");
  w.micro_accel = p.number("micro_accel", w.micro_accel,
                           "bound per axis of the quasi-static micro-acceleration",
                           Check::nonnegative(), "m/s²");
  const Params hs = p.child("heel_strike", "heel-strike impulses near the end of dynamic phases");
  w.heel_strike = hs.boolean("enabled", w.heel_strike, "add heel-strike pulses");
  w.heel_strike_min =
      hs.number("min", w.heel_strike_min, "smallest pulse peak", Check::nonnegative(), "m/s²");
  w.heel_strike_max =
      hs.number("max", w.heel_strike_max, "largest pulse peak", Check::nonnegative(), "m/s²");
  if (w.heel_strike_max < w.heel_strike_min) hs.fail("max", "must be >= min");
  w.heel_strike_duration =
      hs.number("duration", w.heel_strike_duration, "pulse length", Check::positive(), "s");
  // A pulse must fit in the dynamic phase it lands in; one that cannot fit in the nominal phase
  // would silently give a walk with no heel strikes at all.
  const double dynamic_phase = (1.0 - w.quasi_static_fraction) * w.gait_period;
  if (w.heel_strike && !(w.heel_strike_duration < dynamic_phase)) {
    hs.fail("duration",
            "must be shorter than the dynamic phase (1 - quasi_static_fraction) * "
            "gait_period = " +
                std::to_string(dynamic_phase) + " s");
  }
}

void parse_session(const Params& p, CalibrationSessionConfig& s) {
  s.initial_static = p.number("initial_static", s.initial_static, "first static period",
                              Check::nonnegative(), "s");
  s.hold = p.number("hold", s.hold, "time each pose is held still", Check::positive(), "s");
  s.rotation_time =
      p.number("rotation_time", s.rotation_time, "time of each rotation", Check::positive(), "s");
  s.soak = p.number("soak", s.soak, "still time while the temperature changes between blocks",
                    Check::nonnegative(), "s");
  s.poses_per_temperature = static_cast<int>(
      p.integer("poses_per_temperature", s.poses_per_temperature,
                "poses per temperature block: the six faces, then random orientations",
                Check::range(6, 1000)));
  s.temperatures = p.numbers("temperatures", s.temperatures, "temperature of each block",
                             Check::range(-60.0, 150.0), "°C");
  if (s.temperatures.empty()) p.fail("temperatures", "at least one temperature is needed");
  s.rotation_accel =
      p.number("rotation_accel", s.rotation_accel,
               "translation acceleration amplitude during rotations", Check::nonnegative(), "m/s²");
}

}  // namespace

Scenario parse_scenario(const Params& p) {
  Scenario s;
  s.kind = p.text("scenario", s.kind, "what to simulate", {"walking", "calibration_session"});
  s.name = p.text("name", s.name, "output file stem");
  if (s.name.empty() || s.name.find('/') != std::string::npos) {
    p.fail("name", "must be a non-empty file stem without '/'");
  }
  s.seed = static_cast<std::uint64_t>(
      p.integer("seed", 1, "random seed (std::mt19937_64 streams)", Check::nonnegative()));
  s.errors.sample_rate = p.number("sample_rate", s.errors.sample_rate, "IMU sample rate f_s",
                                  Check::range(1.0, 100000.0), "Hz");
  s.errors.gravity =
      p.number("gravity", s.errors.gravity, "local gravity g", Check::positive(), "m/s²");
  const std::string layout = p.text("layout", "seed4", "raw channel layout", {"seed4", "triad"});
  s.channels = layout == "seed4" ? ChannelModel::seed4() : ChannelModel::triad();

  if (s.kind == "walking") {
    s.walking.duration = p.number("duration", 60.0, "length of the run", Check::positive(), "s");
    parse_walking(p.child("motion", "gait and torso motion (ALGORITHM §8.1)"), s.walking);
  } else {
    parse_session(p.child("session", "static multi-pose session (ALGORITHM §3.1)"), s.session);
  }

  const Params temp = p.child("temperature", "sensor temperature");
  if (s.kind == "walking") {  // a calibration session takes its temperatures from `session`
    s.walking.temperature_start =
        temp.number("start", s.walking.temperature_start, "temperature at t = 0",
                    Check::range(-60.0, 150.0), "°C");
    s.walking.temperature_ramp = temp.number("ramp", s.walking.temperature_ramp,
                                             "temperature change over the run", {}, "°C");
    s.walking.temperature_time_constant =
        temp.number("time_constant", 0.0, "0: linear ramp; > 0: exponential warm-up time constant",
                    Check::nonnegative(), "s");
  }
  s.channels.reference_temperature = temp.number("reference", 25.0, "T_ref of the channel model",
                                                 Check::range(-60.0, 150.0), "°C");

  const Params gyro = p.child("gyro", "gyro errors");
  ImuErrorConfig& e = s.errors;
  e.gyro_noise_std = gyro.number("noise_std", e.gyro_noise_std, "white noise per sample",
                                 Check::nonnegative(), "rad/s");
  e.gyro_bias_initial =
      sized(gyro, "bias_initial", e.gyro_bias_initial, "bias b₀ (body axes)", "rad/s");
  e.gyro_bias_random_walk = gyro.number("bias_random_walk", e.gyro_bias_random_walk,
                                        "bias random walk σ_rw", Check::nonnegative(), "rad/s/√s");
  e.gyro_bias_thermal = sized(gyro, "bias_thermal", e.gyro_bias_thermal,
                              "uncalibrated thermal bias drift", "rad/s/°C");
  e.gyro_markov_std = gyro.number("markov_std", e.gyro_markov_std,
                                  "stationary std of the Gauss–Markov bias component",
                                  Check::nonnegative(), "rad/s");
  e.gyro_markov_tau =
      gyro.number("markov_tau", e.gyro_markov_tau,
                  "correlation time of the Gauss–Markov bias component", Check::positive(), "s");
  e.bias_jump_rate =
      gyro.number("bias_jump_rate", e.bias_jump_rate, "bias jumps per second of dynamic motion",
                  Check::nonnegative(), "1/s");
  e.bias_jump_std = gyro.number("bias_jump_std", e.bias_jump_std, "std of each jump per axis",
                                Check::nonnegative(), "rad/s");
  const Params accel = p.child("accel", "accelerometer errors");
  e.accel_noise_std = accel.number("noise_std", e.accel_noise_std, "white noise per sample",
                                   Check::nonnegative(), "m/s²");
  e.nonstationary_gain = p.number("nonstationary_gain", e.nonstationary_gain,
                                  "ρ: noise std × (1 + ρ) in dynamic phases", Check::nonnegative());

  if (layout == "seed4") {
    const Params ch = p.child("channels", "true channel model (seed4 layout)");
    parse_channels(ch.child("accelerometer", "accelerometer channels"), s.channels.accel, "m/s²");
    parse_channels(ch.child("gyroscope", "gyroscope channels"), s.channels.gyro, "rad/s");
  }
  s.faults = parse_faults(
      p.maps("faults", "sensor faults injected into the written samples (faults.hpp)"),
      s.kind == "walking" ? s.walking.duration : std::numeric_limits<double>::infinity());
  return s;
}

Scenario load_scenario(const std::string& path) {
  const ConfigPtr root = load_yaml_file(path);
  const std::string base = std::filesystem::path(path).parent_path().string();
  Params p(root, "scenario", base);
  Scenario s = parse_scenario(p);
  p.check_all_used();
  return s;
}

std::unique_ptr<Trajectory> make_trajectory(const Scenario& s) {
  if (s.kind == "calibration_session") {
    return std::make_unique<CalibrationTrajectory>(s.session, s.seed);
  }
  return std::make_unique<WalkingTrajectory>(s.walking, s.seed);
}

}  // namespace fusegraph::sim
