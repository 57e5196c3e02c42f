// Attitude over time (seed 000, end of III-E and IV-C): consistency gating, a second-order
// Kalman filter and a Gaussian-weighted filter per angle, the prediction fed back to the
// detector, and (beyond the paper) gyro fusion and an altitude gate.
//
// Units: degrees, seconds, degrees/s at this interface; radians inside the gyro filter.
// Frames: roll and pitch of body FRD in world NED (R_wb = Rz·Ry(pitch)·Rx(roll)); gyro rates
// p, q, r are body rates about body x, y, z in rad/s.
#pragma once

#include "horizon/angles.hpp"
#include "horizon/error.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace horizon {

struct GateParams {
  double base_deg = 6.0;               // allowed jump at dt → 0 (detection noise, a few σ)
  double max_roll_rate_deg_s = 180.0;  // expected motion: fastest roll rate of the airframe
  double max_pitch_rate_deg_s = 90.0;  // and pitch rate
  int reinit_after = 5;                // rejections in a row that mean the track, not the frame, is wrong
  void validate() const;
};

// Where the Kalman filter's noise figures come from.
enum class NoiseModel : uint8_t {
  // Learned from the measurements while flying, per angle: the measurement noise R and the
  // process noise q that explain the moments of the measurements' third differences at several
  // time scales (covariance matching over noise_window_s; src/track/noise_estimator.hpp). It
  // needs no truth and no tuning: the camera, the scene, the mount's vibration and the
  // manoeuvres set them. Until it has learned (about half a second), the filter follows the
  // measurements.
  kAdaptive,
  kFixed,  // IV-C: the σ and q below, from offline statistics (`horizon compare` prints them)
};
const char* noise_model_name(NoiseModel model);  // "adaptive", "fixed"

struct KalmanParams {
  NoiseModel noise = NoiseModel::kAdaptive;
  double noise_window_s = 3.0;  // kAdaptive: the estimate's memory, s (it settles within about that)
  // Measurement noise σ of one detection (deg), for kFixed. `horizon compare` prints the raw
  // error σ of a run against its reference.
  double roll_meas_sigma_deg = 0.3, pitch_meas_sigma_deg = 0.5;
  // Process noise: white jerk with spectral density q (deg²/s⁵), for the model
  // angle'' ' = jerk (second-order motion: angle, rate, acceleration), for kFixed.
  double roll_jerk_psd = 2.0e4, pitch_jerk_psd = 2.0e4;
  // Initial state (IV-C: "computed by differentiating the recent measurements"): a quadratic in
  // time fitted to the first init_measurements, regularised by a zero-mean prior on the rate and
  // the acceleration (σ below; 0 = no prior, a plain least-squares fit). With one measurement and
  // a prior this is the textbook diffuse start: angle = z, rate and acceleration from the prior,
  // and the filter itself weighs the next frames. The rate prior is wide; the acceleration priors
  // are chosen with `horizon compare` on a rendered flight other than the ones they are checked on
  // (scripts/flight_table.sh): tight in roll, loose in pitch (the horizon comes back during a
  // pull-out).
  int init_measurements = 1;
  double init_rate_sigma_deg_s = 100.0;
  double roll_init_accel_sigma_deg_s2 = 3.0, pitch_init_accel_sigma_deg_s2 = 300.0;
  void validate() const;
};

struct GaussianParams {
  int window = 10;     // IV-C: K, the number of recent measurements
  double sigma = 3.0;  // IV-C: coefficients exp(−0.5 (k/σ)²), normalised
  void validate() const;
  // The normalised coefficients, oldest first (IV-C: [0.0026 … 0.2350] for K = 10, σ = 3).
  std::vector<double> coefficients() const;
};

// The fastest plausible rate gyro sample, rad/s (PX4's limit): read_imu_csv refuses faster ones.
inline constexpr double kMaxGyroRateRadS = 35.0;

struct GyroParams {
  double rate_noise_deg_s = 0.3;         // gyro white noise σ per sample (deg/s)
  double bias_walk_deg_s_sqrt_s = 0.02;  // bias random walk (deg/s/√s)
  double initial_bias_sigma_deg_s = 1.0;
  // The longest time a gyro rate is held: between two samples, or from the last sample to a
  // frame. A held rate is a guess; over a dropout, a log that ends early or one offset in time,
  // a 1 s hold through a 200°/s² manoeuvre is off by 100°. Past this the gyro counts as missing:
  // the camera-only filter carries the attitude (TrackerOutput::gyro_used = false), and the
  // gyro filter restarts from the camera once samples cover the frames again.
  double max_hold_s = 0.2;
  // Gyro samples faster than this are implausible: the log is in the wrong unit or corrupt, and
  // add_imu() refuses it.
  double max_rate_rad_s = kMaxGyroRateRadS;
  void validate() const;
};

enum class Filter : uint8_t {
  kNone,      // the gated measurement as it is
  kGaussian,  // IV-C: the Gaussian-weighted window
  kKalman,    // IV-C: the second-order Kalman filter (with gyro fusion when IMU samples come)
};
const char* filter_name(Filter filter);  // "none", "gaussian", "kalman"

struct TrackerParams {
  Filter filter = Filter::kKalman;
  GateParams gate;
  KalmanParams kalman;
  GaussianParams gaussian;
  GyroParams gyro;
  double min_altitude_m = 8.0;  // IV-A: detection trusted only above this altitude
  void validate() const;
};

struct ImuSample {
  double t_s = 0;
  double gx_rad_s = 0, gy_rad_s = 0, gz_rad_s = 0;  // body rates p, q, r
};

struct TrackerOutput {
  bool has_attitude = false;      // false before the first fix (and without a gyro in a long gap)
  Attitude attitude;              // filtered (the raw measurement with filter "none")
  bool gated = false;             // the gate rejected this frame's measurement
  bool measurement_used = false;  // the measurement updated the filter
  bool reinitialised = false;
  // With IMU samples: the gyro carried this frame. False: the camera alone, when no sample lies
  // within GyroParams::max_hold_s before the frame (gyro_live false), or in the first frames of
  // adaptive noise, before the camera's noise has its first estimate.
  bool gyro_used = false;
  bool gyro_live = false;  // a gyro sample lies within max_hold_s before this frame
  // The filter's 1σ of `attitude` (deg), when has_attitude: the Kalman or gyro filter's own
  // covariance, the Gaussian window's noise gain on the learned measurement σ, or that σ itself
  // for filter "none".
  double roll_sigma_deg = 0, pitch_sigma_deg = 0;
  // The measurement noise σ learned so far (deg; the starting figures until it has learned).
  double roll_meas_sigma_deg = 0, pitch_meas_sigma_deg = 0;
  std::string note;  // why a measurement was not used
};

// One Tracker per sequence. Feed frames in time order.
class Tracker {
 public:
  explicit Tracker(TrackerParams params);
  ~Tracker();
  // Gyro samples with t_s ≤ the next frame's time (any rate); they drive the prediction.
  void add_imu(const std::vector<ImuSample>& samples);
  // The predicted attitude at t_s (for the detector's prior), if the track is up.
  std::optional<Attitude> predict(double t_s) const;
  // One frame: `measurement` is the detector's attitude (nullopt: no horizon);
  // `altitude_m` < 0 when unknown.
  TrackerOutput update(double t_s, const std::optional<Attitude>& measurement, double altitude_m = -1);
  bool has_gyro() const;
  // Estimated gyro bias about body x, y, z (deg/s), when a gyro is used.
  std::array<double, 3> gyro_bias_deg_s() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace horizon
