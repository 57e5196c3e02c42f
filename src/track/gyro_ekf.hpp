// Beyond the paper: roll and pitch from body rates, corrected by the horizon (an EKF in the
// style of PX4's estimators, one function per step).
//
//   state   x = [φ, θ, b_p, b_q, b_r]   (rad, rad, rad/s ×3): roll, pitch, gyro biases
//   input   ω_m = [p, q, r] + b + n_g,  n_g ~ N(0, σ_g²)  (body rates, rad/s)
//   model   Euler-angle kinematics for R_wb = Rz(ψ)·Ry(θ)·Rx(φ), with ω = ω_m − b:
//             φ̇ = p + tan θ (q sin φ + r cos φ)
//             θ̇ = q cos φ − r sin φ
//           ḃ = n_b, n_b ~ N(0, σ_b²)   (bias random walk)
//   measure z = [φ, θ] + v from the horizon, v ~ N(0, diag(σ_φ², σ_θ²)); the roll innovation
//           is wrapped to (−π, π].
// Yaw does not enter φ̇, θ̇, so it is not estimated. Near θ = ±90° the kinematics are singular:
// the propagation clamps |θ| at 89.9°.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

namespace horizon::track {

struct GyroEkfNoise {
  double rate_sigma_rad_s;        // σ_g per sample
  double bias_walk_rad_s_sqrt_s;  // σ_b
  double initial_bias_sigma_rad_s;
  double roll_meas_sigma_rad, pitch_meas_sigma_rad;
};

class GyroEkf {
 public:
  explicit GyroEkf(GyroEkfNoise noise);
  bool initialised() const { return init_; }
  void initialise(double t_s, double roll_rad, double pitch_rad);
  // Propagate with one gyro sample held over [time(), t_s].
  void predict(double t_s, const cv::Vec3d& omega_meas_rad_s);
  void update(double roll_rad, double pitch_rad);
  double roll_rad() const { return x_(0); }
  double pitch_rad() const { return x_(1); }
  cv::Vec3d bias_rad_s() const { return {x_(2), x_(3), x_(4)}; }
  double roll_sigma_rad() const { return std::sqrt(std::max(0.0, P_(0, 0))); }
  double pitch_sigma_rad() const { return std::sqrt(std::max(0.0, P_(1, 1))); }
  // New measurement noise σ (an adaptive estimate), rad, from the next update on.
  void set_meas_sigma(double roll_rad, double pitch_rad) {
    n_.roll_meas_sigma_rad = roll_rad;
    n_.pitch_meas_sigma_rad = pitch_rad;
  }
  double time_s() const { return t_; }
  void reset() { init_ = false; }

 private:
  GyroEkfNoise n_;
  bool init_ = false;
  double t_ = 0;
  cv::Vec<double, 5> x_;
  cv::Matx<double, 5, 5> P_;
};

}  // namespace horizon::track
