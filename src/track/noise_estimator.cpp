#include "track/noise_estimator.hpp"

#include "horizon/angles.hpp"

#include <algorithm>
#include <cmath>

namespace horizon::track {

namespace {
// The autocovariance of a scale-1 third difference at lags 0, 1, 2: a_j · q dt⁵ + b_j · R.
constexpr std::array<double, 3> kMotion{11.0 / 20, 13.0 / 60, 1.0 / 120};
constexpr std::array<double, 3> kNoise{20, -15, 6};
// A scale's variance counts once it holds this many differences' weight.
constexpr double kMinScaleWeight = 5;

double dot(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
}  // namespace

NoiseEstimator::NoiseEstimator(NoiseEstimatorParams params, bool wraps, double guess_sigma_deg)
    : p_(params),
      wraps_(wraps),
      r_(params.min_sigma_deg * params.min_sigma_deg),
      q_(params.follow_jerk_psd),
      r_estimate_(guess_sigma_deg * guess_sigma_deg) {}

void NoiseEstimator::add(double t_s, double z_deg) {
  if (n_ > 0) {
    const double dt = t_s - t_last_;
    if (wraps_) z_deg = z_[size_t(head_)] + wrap_deg_180(z_deg - z_[size_t(head_)]);
    // Equally spaced within 10 % of the run's interval: else a new run starts here.
    if (!(dt > 0) || (n_ >= 2 && std::fabs(dt - dt_) > 0.1 * dt_)) n_ = 0;
    if (n_ == 1) {
      dt_ = dt;
      keep_ = std::exp(-dt / p_.window_s);
    }
  }
  if (n_ == 0) nd_ = 0;
  head_ = (head_ + 1) % kHistory;
  z_[size_t(head_)] = z_deg;
  t_last_ = t_s;
  n_ = std::min(n_ + 1, kHistory);
  if (n_ < 4) return;
  fold_scales();
  solve_meas_var();
  solve_jerk_psd(dt_);
  if (learned_) r_estimate_ = r_;  // before, a few differences would give a σ from noise
  if (!learned_) {                 // not yet: follow the measurements
    r_ = p_.min_sigma_deg * p_.min_sigma_deg;
    q_ = p_.follow_jerk_psd;
  }
}

std::optional<double> NoiseEstimator::provisional_meas_var() const {
  if (learned_) return r_estimate_;
  if (differences_ < 1 || !(var_weight_[0] > 0)) return std::nullopt;
  return std::clamp(var_[0] / var_weight_[0] / 20, p_.min_sigma_deg * p_.min_sigma_deg,
                    p_.max_sigma_deg * p_.max_sigma_deg);
}

// The newest difference of every scale the run spans into its weighted variance (all scales
// age together), and scale 1's into the lag moments.
void NoiseEstimator::fold_scales() {
  auto at = [&](int back) { return z_[size_t((head_ - back + kHistory) % kHistory)]; };
  for (int s = 0; s < kScales; ++s) {
    var_[size_t(s)] *= keep_;
    var_weight_[size_t(s)] *= keep_;
    const int m = 1 << s;
    if (n_ < 3 * m + 1) continue;
    const double d = at(0) - 3 * at(m) + 3 * at(2 * m) - at(3 * m);
    var_[size_t(s)] += d * d;
    var_weight_[size_t(s)] += 1;
    if (s == 0) fold_scale1(d);
  }
}

void NoiseEstimator::fold_scale1(double d) {
  d_ = {d, d_[0], d_[1]};
  nd_ = std::min(nd_ + 1, 3);
  if (nd_ < 3) return;
  for (size_t j = 0; j < 3; ++j) lag_[j] = keep_ * lag_[j] + d_[0] * d_[j];
  lag_weight_ = keep_ * lag_weight_ + 1;
  if (++differences_ >= p_.min_differences) learned_ = true;
}

// R from the scale-1 lag moments: min ‖a·Qd + b·R − c‖² over Qd ≥ 0, R ≥ σ_min² (the
// unconstrained solution, else each bound held in turn), then at most σ_max².
void NoiseEstimator::solve_meas_var() {
  if (lag_weight_ <= 0) return;
  const std::array<double, 3> c{lag_[0] / lag_weight_, lag_[1] / lag_weight_, lag_[2] / lag_weight_};
  const double r_min = p_.min_sigma_deg * p_.min_sigma_deg;
  const double aa = dot(kMotion, kMotion), ab = dot(kMotion, kNoise), bb = dot(kNoise, kNoise);
  const double ac = dot(kMotion, c), bc = dot(kNoise, c), det = aa * bb - ab * ab;
  double qd = (bb * ac - ab * bc) / det, r = (aa * bc - ab * ac) / det;
  if (qd < 0) r = bc / bb;
  r_ = std::clamp(r, r_min, p_.max_sigma_deg * p_.max_sigma_deg);
}

// q from each scale's excess over the noise, E[d²] − 20 R = 11/20 · q (m dt)⁵, averaged in log
// with the motion's share of E[d²] as the weight.
void NoiseEstimator::solve_jerk_psd(double dt) {
  double sum_w = 0, sum_wlog = 0;
  for (int s = 0; s < kScales; ++s) {
    if (var_weight_[size_t(s)] < kMinScaleWeight) continue;
    const double v = var_[size_t(s)] / var_weight_[size_t(s)], excess = v - 20 * r_;
    if (!(excess > 0)) continue;
    const double share = std::min(1.0, excess / v), m_dt = (1 << s) * dt;
    sum_w += share;
    sum_wlog += share * std::log(excess / (11.0 / 20 * std::pow(m_dt, 5)));
  }
  if (sum_w > 0) q_ = std::clamp(std::exp(sum_wlog / sum_w), p_.min_jerk_psd, p_.max_jerk_psd);
}

}  // namespace horizon::track
