// read_attitude_params (see attitude_params.hpp). Every default is the value used for every
// recording (docs/RESULTS.md "Attitude estimator": chosen physically and by cross-validation).
#include "attitude_params.hpp"

namespace fusegraph::attitude {
namespace {

// Noise densities and the gyro bias the filter starts from and tracks.
void read_noise_and_bias(const Params& p, AttitudeFilterParams& c) {
  c.tau_acc = p.number("tau_acc_s", c.tau_acc,
                       "averaging time of the dynamic accelerations (the inertial-frame low-pass "
                       "time constant; sets the pseudo-velocity noise r_c = g²q_ε τ⁴/4)",
                       Check::positive(), "s");
  c.gyro_noise = p.number("gyro_noise_density", c.gyro_noise, "gyro white-noise density",
                          Check::positive(), "rad/s/√Hz");
  c.bias_sigma_init = p.number("bias_sigma_init", c.bias_sigma_init,
                               "initial gyro-bias σ per axis, also the cap of its variance",
                               Check::positive(), "rad/s");
  c.bias_random_walk = p.number("bias_random_walk", c.bias_random_walk, "gyro-bias random walk",
                                Check::nonnegative(), "rad/s/√s");
  c.bias_max =
      p.number("bias_max", c.bias_max, "|b̂| per axis is clipped here", Check::positive(), "rad/s");
  c.estimate_bias = p.boolean("estimate_bias", c.estimate_bias,
                              "estimate the gyro bias (false: it stays at initial_bias)");
  const std::vector<double> b0 =
      p.numbers("initial_bias", {c.initial_bias.x(), c.initial_bias.y(), c.initial_bias.z()},
                "initial gyro bias (x, y, z)", {}, "rad/s");
  if (b0.size() != 3) p.fail("initial_bias", "needs 3 numbers");
  c.initial_bias = Eigen::Vector3d(b0[0], b0[1], b0[2]);
}

// The zero-velocity and bias updates, and when the body counts as at rest.
void read_rest_detection(const Params& p, AttitudeFilterParams& c) {
  c.rest_velocity_noise =
      p.number("rest_velocity_noise", c.rest_velocity_noise,
               "zero-velocity update noise density at rest", Check::positive(), "m/s·√s");
  c.rest_bias_noise = p.number("rest_bias_noise", c.rest_bias_noise,
                               "bias measurement noise density at rest (low-passed gyro); no "
                               "smaller than gyro_noise_density",
                               Check::positive(), "rad/s·√s");
  c.rest_updates =
      p.boolean("rest_updates", c.rest_updates, "zero-velocity and bias updates while at rest");
  c.rest.gyro_threshold =
      p.number("rest_gyro_threshold", c.rest.gyro_threshold,
               "rest: |ω − ω_lp| and |ω_lp| per axis below this", Check::positive(), "rad/s");
  c.rest.gyro_max = c.rest.gyro_threshold;
  c.rest.accel_threshold = p.number("rest_accel_threshold", c.rest.accel_threshold,
                                    "rest: |a − a_lp| below this", Check::positive(), "m/s²");
  c.rest.min_duration =
      p.number("rest_min_s", c.rest.min_duration, "rest: the conditions must hold this long",
               Check::positive(), "s");
  c.rest.filter_time =
      p.number("rest_filter_s", c.rest.filter_time,
               "rest: time constant of each of the two low-pass sections", Check::positive(), "s");
}

// Acquiring the tilt at the start and after a gap, and the quasi-static evidence it uses.
void read_acquisition(const Params& p, AttitudeFilterParams& c) {
  c.acquire = p.number("acquire_s", c.acquire,
                       "at the start and after a long gap, the tilt is that of the mean specific "
                       "force in the gyro frame over this long (or until rest)",
                       Check::positive(), "s");
  c.velocity_sigma_acquired =
      p.number("velocity_sigma_acquired", c.velocity_sigma_acquired,
               "the body's speed is unknown to this σ when an acquisition ends in motion",
               Check::nonnegative(), "m/s");
  c.tilt_sigma_max =
      p.number("tilt_sigma_max", c.tilt_sigma_max, "the tilt variance stops growing at this σ",
               Check::positive(), "rad");
  c.quasi_static_accel =
      p.number("quasi_static_accel", c.quasi_static_accel,
               "acquisition: a sample is quasi-static when | ‖a‖ − g | is below this (and ‖ω‖ "
               "below quasi_static_gyro), or when the qri input says so",
               Check::positive(), "m/s²");
  c.quasi_static_gyro = p.number("quasi_static_gyro", c.quasi_static_gyro,
                                 "quasi-static: ‖ω − b̂‖ below this", Check::positive(), "rad/s");
  c.quasi_static_min = p.number("quasi_static_min_s", c.quasi_static_min,
                                "acquisition: quasi-static evidence must hold this long to count",
                                Check::nonnegative(), "s");
}

// Faults: a frozen sensor, gyro spikes, shocks and gaps too long to bridge.
void read_fault_rejection(const Params& p, AttitudeFilterParams& c) {
  c.stuck_time =
      p.number("stuck_s", c.stuck_time,
               "readings bit-identical (every gyro and accelerometer channel) this long are a "
               "frozen sensor: rejected, so the next fresh one re-acquires (0 = off)",
               Check::nonnegative(), "s");
  c.gyro_spike = p.number("gyro_spike", c.gyro_spike,
                          "a gyro sample this far (any axis) from the mean of its two neighbours, "
                          "which agree to half of it, is an outlier: its rotation is replaced by "
                          "theirs (0 = off)",
                          Check::nonnegative(), "rad/s");
  c.shock_accel = p.number("shock_accel", c.shock_accel,
                           "a shock: a pulse of | ‖a‖ − g | peaking beyond this (walking: ≤ 3 g), "
                           "at most shock_width_s wide at half height; the rotation the gyro "
                           "reported through it grows the tilt variance (0 = off)",
                           Check::nonnegative(), "m/s²");
  c.shock_width = p.number("shock_width_s", c.shock_width,
                           "a shock's pulse is at most this wide at half its height (a collision); "
                           "a wider one is the body's motion",
                           Check::positive(), "s");
  c.max_gap = p.number("max_gap_s", c.max_gap,
                       "a longer stamp gap is not bridged with the gyro: the tilt is re-acquired",
                       Check::positive(), "s");
}

// The correction schedule, the sensors' relative timing, gravity and the sensor ranges.
void read_timing_and_ranges(const Params& p, AttitudeFilterParams& c) {
  c.correction_interval = p.number(
      "correction_interval_s", c.correction_interval,
      "the covariance is propagated and the correction made once per interval of at least this "
      "length (0: every sample); far below the loop's time constant, it changes nothing but cost",
      Check::nonnegative(), "s");
  c.accel_delay = p.number("accel_delay_s", c.accel_delay,
                           "the accelerometer's delay behind the gyro (its harder low-pass); the "
                           "specific force is rotated with the attitude of its own instant",
                           Check::range(-0.1, 0.1), "s");
  c.gyro_latency = p.number(
      "gyro_latency_s", c.gyro_latency,
      "how long the IMU's samples lag the motion they measure (its filters' group delay); the "
      "estimate at each stamp is propagated over this long with the current rate. Not "
      "identifiable from IMU data: take it from the datasheet or a synchronised reference",
      Check::range(-0.1, 0.1), "s");
  c.gravity = p.number("gravity", c.gravity, "gravity magnitude", Check::positive(), "m/s²");
  c.accel_max = p.number("accel_max", c.accel_max,
                         "sensor range: a larger |a_i| is saturated or absurd (no correction)",
                         Check::positive(), "m/s²");
  c.gyro_max = p.number("gyro_max", c.gyro_max,
                        "sensor range: a larger |ω_i| is rejected (the sample is skipped)",
                        Check::positive(), "rad/s");
}

}  // namespace

AttitudeFilterParams read_attitude_params(const Params& p) {
  AttitudeFilterParams c;
  read_noise_and_bias(p, c);
  read_rest_detection(p, c);
  read_acquisition(p, c);
  read_fault_rejection(p, c);
  read_timing_and_ranges(p, c);
  return c;
}

void AttitudePorts::declare(Ports& ports) {
  ports.input("gyro", types::kVector3, gyro, "body rate, rad/s (its stamps are the clock)");
  ports.input("accel", types::kVector3, accel, "specific force, m/s²");
  ports.optional_input("qri", types::kFlag, qri,
                       "quasi-static evidence (gravity_monitor.qri): re-acquire the tilt here");
  ports.output("quaternion", types::kQuaternion, quaternion, "orientation sensor→ENU");
  ports.output("euler", types::kEuler, euler, "ZYX roll, pitch, yaw, rad");
}

}  // namespace fusegraph::attitude
