// Second-order Kalman filter for one angle (seed 000, IV-C: "a second-order motion model to
// predict the angle, angular rate and angular acceleration ... initial values computed by
// differentiating the recent measurements ... measurement noise ... by offline statistics").
//
//   state    x = [a, ȧ, ä]  (deg, deg/s, deg/s²)
//   model    ȧ̈ = w, white jerk of spectral density q (deg²/s⁵)
//   F(dt)  = [[1, dt, dt²/2], [0, 1, dt], [0, 0, 1]]
//   Q(dt)  = q·[[dt⁵/20, dt⁴/8, dt³/6], [dt⁴/8, dt³/3, dt²/2], [dt³/6, dt²/2, dt]]
//   measure z = a + v, v ~ N(0, σ²)  (H = [1, 0, 0])
//   init   x₀ = argmin Σ (z_k − a − ȧ·τ_k − ä·τ_k²/2)²/σ² + ȧ²/σ_ȧ² + ä²/σ_ä²  over the first
//          measurements (τ_k = t_k − t_last), P₀ = the inverse of that quadratic form's Hessian
// Roll wraps at ±180°: innovations and the stored angle are wrapped to (−180, 180].
#pragma once

#include <array>
#include <vector>

namespace horizon::track {

class AngleKalman {
 public:
  // Prior σ of the initial rate (deg/s) and acceleration (deg/s²); 0 = none (least squares).
  AngleKalman(double meas_sigma_deg, double jerk_psd, int init_measurements, bool wraps,
              double init_rate_sigma_deg_s = 0, double init_accel_sigma_deg_s2 = 0);
  bool initialised() const { return init_; }
  void reset();
  // Move the state to time t_s (no-op before initialisation).
  void predict_to(double t_s);
  // Measurement at time t_s (call predict_to(t_s) first once initialised).
  void update(double t_s, double z_deg);
  double angle_deg() const { return x_[0]; }
  double rate_deg_s() const { return x_[1]; }
  // Angle extrapolated to t_s without changing the state.
  double predicted_deg(double t_s) const;
  double angle_sigma_deg() const;
  // The angle's σ extrapolated to t_s (P₀₀ of F P Fᵀ + Q) without changing the state.
  double predicted_sigma_deg(double t_s) const;
  double time_s() const { return t_; }
  // New noise figures (an adaptive estimate): R = σ² (deg²) and q (deg²/s⁵) from the next step on.
  void set_noise(double meas_var_deg2, double jerk_psd);

 private:
  void initialise(double t_s);  // from the first measurements (init above)
  void measurement_update(double z_deg);
  double r_, q_;
  int n_init_;
  double prior_precision_[3];  // 1/σ² of the initial angle (0: none), rate and acceleration
  bool wraps_;
  bool init_ = false;
  double t_ = 0;
  std::array<double, 3> x_{};
  std::array<std::array<double, 3>, 3> P_{};
  std::vector<std::pair<double, double>> first_;  // (t, z) before initialisation
};

}  // namespace horizon::track
