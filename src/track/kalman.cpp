#include "track/kalman.hpp"

#include "horizon/angles.hpp"

#include <opencv2/core.hpp>

#include <cmath>

namespace horizon::track {

AngleKalman::AngleKalman(double meas_sigma_deg, double jerk_psd, int init_measurements, bool wraps,
                         double init_rate_sigma_deg_s, double init_accel_sigma_deg_s2)
    : r_(meas_sigma_deg * meas_sigma_deg), q_(jerk_psd), n_init_(std::max(1, init_measurements)), wraps_(wraps) {
  prior_precision_[0] = 0;
  prior_precision_[1] = init_rate_sigma_deg_s > 0 ? 1 / (init_rate_sigma_deg_s * init_rate_sigma_deg_s) : 0;
  prior_precision_[2] = init_accel_sigma_deg_s2 > 0 ? 1 / (init_accel_sigma_deg_s2 * init_accel_sigma_deg_s2) : 0;
}

void AngleKalman::reset() {
  init_ = false;
  first_.clear();
}

double AngleKalman::predicted_deg(double t_s) const {
  const double dt = t_s - t_;
  const double a = x_[0] + x_[1] * dt + 0.5 * x_[2] * dt * dt;
  return wraps_ ? wrap_deg_180(a) : a;
}

double AngleKalman::angle_sigma_deg() const { return std::sqrt(std::max(0.0, P_[0][0])); }

// P₀₀ of F P Fᵀ + q Q for F's first row f = [1, dt, dt²/2]: f P fᵀ + q dt⁵/20.
double AngleKalman::predicted_sigma_deg(double t_s) const {
  const double dt = std::max(0.0, t_s - t_);
  const double f[3] = {1, dt, 0.5 * dt * dt};
  double v = q_ * std::pow(dt, 5) / 20;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v += f[i] * P_[size_t(i)][size_t(j)] * f[j];
  return std::sqrt(std::max(0.0, v));
}

// The covariance is scaled with R: in a steady state P is proportional to R at a given q/R, and a
// state certain to the old R's scale would otherwise shut out the measurements after R grows.
void AngleKalman::set_noise(double meas_var_deg2, double jerk_psd) {
  if (init_ && r_ > 0 && meas_var_deg2 != r_) {
    const double scale = meas_var_deg2 / r_;
    for (auto& row : P_)
      for (double& v : row) v *= scale;
  }
  r_ = meas_var_deg2;
  q_ = jerk_psd;
}

void AngleKalman::predict_to(double t_s) {
  if (!init_) return;
  const double dt = t_s - t_;
  if (dt <= 0) return;
  // x ← F x
  x_[0] += x_[1] * dt + 0.5 * x_[2] * dt * dt;
  x_[1] += x_[2] * dt;
  if (wraps_) x_[0] = wrap_deg_180(x_[0]);
  // P ← F P Fᵀ + Q
  const double F[3][3] = {{1, dt, 0.5 * dt * dt}, {0, 1, dt}, {0, 0, 1}};
  double FP[3][3] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) FP[i][j] += F[i][k] * P_[k][j];
  const double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
  const double Q[3][3] = {{d5 / 20, d4 / 8, d3 / 6}, {d4 / 8, d3 / 3, d2 / 2}, {d3 / 6, d2 / 2, dt}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += FP[i][k] * F[j][k];
      P_[i][j] = s + q_ * Q[i][j];
    }
  t_ = t_s;
}

void AngleKalman::update(double t_s, double z) {
  if (init_) return measurement_update(z);
  // Unwrap against the previous one so differences across ±180° are right.
  if (wraps_ && !first_.empty()) z = first_.back().second + wrap_deg_180(z - first_.back().second);
  first_.emplace_back(t_s, z);
  if (int(first_.size()) >= n_init_) initialise(t_s);
}

// Initial state from the first measurements (IV-C: "computed by differentiating the recent
// measurements"): a polynomial in (t − t_last) of degree up to 2 — angle, rate and acceleration
// at the last one — fitted by least squares, regularised by the zero-mean prior on rate and
// acceleration when one is given, with covariance the inverse of the normal matrix. The
// difference quotient of noisy neighbours alone would start the rate tens of °/s off; a
// straight line lags behind a manoeuvre that is still accelerating, as when the horizon comes
// back during a pull-out.
void AngleKalman::initialise(double t_s) {
  const size_t n = first_.size();
  const double t_ref = first_[n - 1].first;
  const bool prior = prior_precision_[1] > 0 && prior_precision_[2] > 0;
  const int degree = prior ? 2 : (n >= 3 ? 2 : int(n) - 1);
  cv::Matx33d N = cv::Matx33d::zeros();  // normal matrix AᵀA/σ² + prior precision
  cv::Vec3d b(0, 0, 0);
  for (const auto& [t, zz] : first_) {
    const double dt = t - t_ref;
    const double basis[3] = {1.0, dt, 0.5 * dt * dt};
    for (int i = 0; i <= degree; ++i) {
      b[i] += basis[i] * zz / r_;
      for (int j = 0; j <= degree; ++j) N(i, j) += basis[i] * basis[j] / r_;
    }
  }
  for (int i = 0; i < 3; ++i) N(i, i) += prior_precision_[i];
  for (int i = degree + 1; i < 3; ++i) N(i, i) = 1.0;  // unused terms: identity, state 0
  const cv::Matx33d C = N.inv(cv::DECOMP_SVD);
  x_ = {0, 0, 0};
  const cv::Vec3d sol = C * b;
  for (int i = 0; i <= degree; ++i) x_[size_t(i)] = sol[i];
  if (wraps_) x_[0] = wrap_deg_180(x_[0]);
  P_ = {{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}};
  for (int i = 0; i <= degree; ++i)
    for (int j = 0; j <= degree; ++j) P_[size_t(i)][size_t(j)] = C(i, j);
  if (degree < 1) P_[1][1] = 1e4;  // rate unknown: (100 °/s)²
  if (degree < 2) P_[2][2] = 1e6;  // acceleration unknown: (1000 °/s²)²
  t_ = t_s;
  init_ = true;
  first_.clear();
}

// y = z − H x (wrapped for roll), S = H P Hᵀ + R, K = P Hᵀ / S, x ← x + K y, P ← (I − K H) P.
void AngleKalman::measurement_update(double z) {
  double y = z - x_[0];
  if (wraps_) y = wrap_deg_180(y);
  const double S = P_[0][0] + r_;
  const double K[3] = {P_[0][0] / S, P_[1][0] / S, P_[2][0] / S};
  for (int i = 0; i < 3; ++i) x_[i] += K[i] * y;
  if (wraps_) x_[0] = wrap_deg_180(x_[0]);
  const double row0[3] = {P_[0][0], P_[0][1], P_[0][2]};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) P_[i][j] -= K[i] * row0[j];
}

}  // namespace horizon::track
