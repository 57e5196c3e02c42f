#include "track/kalman.hpp"

#include "horizon/attitude.hpp"

#include <cmath>

namespace horizon::track {

AngleKalman::AngleKalman(double meas_sigma_deg, double jerk_psd, int init_measurements, bool wraps)
    : r_(meas_sigma_deg * meas_sigma_deg), q_(jerk_psd), n_init_(std::max(1, init_measurements)), wraps_(wraps) {}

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
  if (!init_) {
    // Unwrap against the previous one so differences across ±180° are right.
    if (wraps_ && !first_.empty()) z = first_.back().second + wrap_deg_180(z - first_.back().second);
    first_.emplace_back(t_s, z);
    if (int(first_.size()) < n_init_) return;
    // Initial state from the first measurements (IV-C: "computed by differentiating the recent
    // measurements"): a least-squares line through them gives the angle and the rate — the
    // difference quotient of noisy neighbours would start the rate tens of °/s off; the
    // acceleration starts at 0 with a wide variance.
    const size_t n = first_.size();
    const double t_ref = first_[n - 1].first;
    double st = 0, sz = 0, stt = 0, stz = 0;
    for (const auto& [t, zz] : first_) {
      const double dt = t - t_ref;
      st += dt; sz += zz; stt += dt * dt; stz += dt * zz;
    }
    const double den = double(n) * stt - st * st;
    const double rate = (n >= 2 && den > 1e-12) ? (double(n) * stz - st * sz) / den : 0.0;
    const double a0 = (sz - rate * st) / double(n);  // the line's value at t_ref
    x_ = {a0, rate, 0};
    double span = n >= 2 ? std::max(1e-3, t_ref - first_.front().first) : 1.0;
    double var_v = n >= 2 ? 12.0 * r_ / (double(n) * span * span) : 1e4;
    double var_a = 1e4;
    if (wraps_) x_[0] = wrap_deg_180(x_[0]);
    P_ = {{{r_, 0, 0}, {0, var_v, 0}, {0, 0, var_a}}};
    t_ = t_s;
    init_ = true;
    first_.clear();
    return;
  }
  // y = z − H x (wrapped for roll), S = H P Hᵀ + R, K = P Hᵀ / S.
  double y = z - x_[0];
  if (wraps_) y = wrap_deg_180(y);
  const double S = P_[0][0] + r_;
  const double K[3] = {P_[0][0] / S, P_[1][0] / S, P_[2][0] / S};
  for (int i = 0; i < 3; ++i) x_[i] += K[i] * y;
  if (wraps_) x_[0] = wrap_deg_180(x_[0]);
  // P ← (I − K H) P
  const double row0[3] = {P_[0][0], P_[0][1], P_[0][2]};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) P_[i][j] -= K[i] * row0[j];
}

}  // namespace horizon::track
