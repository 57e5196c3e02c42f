// The measurement and process noise of one angle, learned from its measurements while flying
// (covariance matching on differences, in the manner of autocovariance least squares).
//
// Model (AngleKalman's): the angle's third derivative is white jerk of spectral density q
// (deg²/s⁵), and each measurement carries white noise of variance R (deg²), frames every dt.
// The third difference at scale m, d = z_k − 3 z_{k−m} + 3 z_{k−2m} − z_{k−3m}, removes the
// angle, its rate and its acceleration:
//
//   E[d²]               = 11/20 · q (m dt)⁵ + 20 R
//   at m = 1, lag 1:      13/60 · q dt⁵     − 15 R
//   at m = 1, lag 2:       1/120 · q dt⁵    +  6 R
//
// (the motion through triple integration, whose kernel is the quadratic B-spline, the noise
// through the coefficients 1, −3, 3, −1).
//
// R: at scale 1 the noise fills the three moments with its own signature (20, −15, 6), which
//    least squares separates from the motion's; this holds whatever the motion's spectrum.
// q: the motion grows as m⁵ and the noise does not, so the excess of E[d²] over 20 R at scales
//    m = 1, 2, 4, 8, 16 gives q once per scale; the estimate is their geometric mean weighted by
//    the share of the motion in each. Real manoeuvres are not white jerk: this weighs most the
//    scales where motion and noise are alike, which are the ones that set the filter's gain.
//
// The moments are weighted by exp(−age/window_s). Until a run has given `min_differences`, the
// estimate is "follow the measurements" (R at its floor, q at follow_jerk_psd): a filter that
// does not yet know the noise should not smooth. No filter state enters, so the estimate cannot
// chase the filter's own lag.
//
// Only equally spaced measurements form differences (a frame without a horizon ends the run); the
// moments keep what they have learned across such breaks and across a restart of the track,
// since the camera's noise does not change with them.
#pragma once

#include <array>
#include <optional>

namespace horizon::track {

struct NoiseEstimatorParams {
  double window_s = 3.0;                              // memory of the moments, s
  double min_sigma_deg = 0.003, max_sigma_deg = 5.0;  // bounds on √R
  double min_jerk_psd = 1.0, max_jerk_psd = 1e9;      // bounds on q, deg²/s⁵
  double follow_jerk_psd = 1e8;                       // q before the noise is learned
  int min_differences = 10;                           // scale-1 differences before it is
};

class NoiseEstimator {
 public:
  static constexpr int kScales = 5;                  // m = 1, 2, 4, 8, 16
  static constexpr int kHistory = 3 * (1 << 4) + 1;  // samples a scale-16 difference spans

  // `guess_sigma_deg`: the measurement σ to report before anything is learned.
  NoiseEstimator(NoiseEstimatorParams params, bool wraps, double guess_sigma_deg);
  // A measurement the filter used, in time order (deg; roll is unwrapped here).
  void add(double t_s, double z_deg);
  // The run of equally spaced measurements ends (a gap); the moments are kept.
  void break_run() { n_ = 0; }
  double meas_var() const { return r_; }  // R for the filter, deg² (its floor until learned)
  double jerk_psd() const { return q_; }  // q for the filter, deg²/s⁵
  // The best estimate of R so far, to report as the measurements' σ²: the guess until learned,
  // then what the moments give.
  double estimated_meas_var() const { return r_estimate_; }
  // Before R is learned, once three scale-1 differences are in: their mean square over 20, the
  // noise-only reading of E[d²] = motion + 20 R. It errs high (any motion counts as noise), which
  // is the safe side for a filter that would otherwise take the camera's noise for gyro bias.
  // Once learned: estimated_meas_var(). Before: nothing.
  std::optional<double> provisional_meas_var() const;
  bool learned() const { return learned_; }

 private:
  void fold_scale1(double d);
  void fold_scales();
  void solve_meas_var();
  void solve_jerk_psd(double dt);
  NoiseEstimatorParams p_;
  bool wraps_;
  double r_, q_;
  double r_estimate_;
  bool learned_ = false;
  std::array<double, kHistory> z_{};  // ring of the run's last measurements
  int head_ = 0, n_ = 0;              // newest slot, and how many of the run are held
  double t_last_ = 0, dt_ = 0;        // the last time and the run's interval
  double keep_ = 1;                   // exp(−dt/window_s)
  std::array<double, 3> d_{};         // the last scale-1 differences, newest first
  int nd_ = 0;
  std::array<double, 3> lag_{};  // weighted sums of d_k d_{k−j}, j = 0, 1, 2 (scale 1)
  double lag_weight_ = 0;
  std::array<double, kScales> var_{}, var_weight_{};  // weighted sums of d² per scale
  int differences_ = 0;
};

}  // namespace horizon::track
