#include "track/gyro_ekf.hpp"
#include "horizon/angles.hpp"

#include <cmath>

namespace horizon::track {

GyroEkf::GyroEkf(GyroEkfNoise noise) : n_(noise) {}

void GyroEkf::initialise(double t_s, double roll, double pitch) {
  x_ = cv::Vec<double, 5>(roll, pitch, 0, 0, 0);
  P_ = cv::Matx<double, 5, 5>::zeros();
  P_(0, 0) = n_.roll_meas_sigma_rad * n_.roll_meas_sigma_rad;
  P_(1, 1) = n_.pitch_meas_sigma_rad * n_.pitch_meas_sigma_rad;
  for (int i = 2; i < 5; ++i) P_(i, i) = n_.initial_bias_sigma_rad_s * n_.initial_bias_sigma_rad_s;
  t_ = t_s;
  init_ = true;
}

void GyroEkf::predict(double t_s, const cv::Vec3d& wm) {
  if (!init_) return;
  const double dt = t_s - t_;
  if (dt <= 0) return;
  const double phi = x_(0), theta = std::clamp(x_(1), -1.5690, 1.5690);
  const double p = wm[0] - x_(2), q = wm[1] - x_(3), r = wm[2] - x_(4);
  const double sp = std::sin(phi), cp = std::cos(phi), tt = std::tan(theta), ct = std::cos(theta);
  // f(x, ω)
  const double phi_dot = p + tt * (q * sp + r * cp);
  const double theta_dot = q * cp - r * sp;
  // A = ∂f/∂x; G = ∂f/∂ω = −(bias columns of A)
  cv::Matx<double, 5, 5> A = cv::Matx<double, 5, 5>::zeros();
  A(0, 0) = tt * (q * cp - r * sp);
  A(0, 1) = (q * sp + r * cp) / (ct * ct);
  A(0, 2) = -1;
  A(0, 3) = -tt * sp;
  A(0, 4) = -tt * cp;
  A(1, 0) = -q * sp - r * cp;
  A(1, 3) = -cp;
  A(1, 4) = sp;
  const cv::Matx<double, 5, 5> F = cv::Matx<double, 5, 5>::eye() + A * dt;
  cv::Matx<double, 5, 3> G = cv::Matx<double, 5, 3>::zeros();
  for (int j = 0; j < 3; ++j) {
    G(0, j) = -A(0, 2 + j);
    G(1, j) = -A(1, 2 + j);
  }
  const double sg2 = n_.rate_sigma_rad_s * n_.rate_sigma_rad_s,
               sb2 = n_.bias_walk_rad_s_sqrt_s * n_.bias_walk_rad_s_sqrt_s;
  cv::Matx<double, 5, 5> Q = (G * G.t()) * (sg2 * dt * dt);  // the rate noise integrated over dt
  for (int i = 2; i < 5; ++i) Q(i, i) += sb2 * dt;
  x_(0) = phi + phi_dot * dt;
  x_(1) = x_(1) + theta_dot * dt;
  x_(0) = std::remainder(x_(0), 2 * kPi);
  P_ = F * P_ * F.t() + Q;
  t_ = t_s;
}

void GyroEkf::update(double roll, double pitch) {
  if (!init_) return;
  // H = [I₂ 0]; y = z − H x (roll wrapped); S = H P Hᵀ + R; K = P Hᵀ S⁻¹.
  const cv::Vec2d y(std::remainder(roll - x_(0), 2 * kPi), pitch - x_(1));
  cv::Matx22d S(P_(0, 0) + n_.roll_meas_sigma_rad * n_.roll_meas_sigma_rad, P_(0, 1), P_(1, 0),
                P_(1, 1) + n_.pitch_meas_sigma_rad * n_.pitch_meas_sigma_rad);
  cv::Matx<double, 5, 2> PHt;
  for (int i = 0; i < 5; ++i) {
    PHt(i, 0) = P_(i, 0);
    PHt(i, 1) = P_(i, 1);
  }
  const cv::Matx<double, 5, 2> K = PHt * S.inv();
  x_ += K * y;
  x_(0) = std::remainder(x_(0), 2 * kPi);
  cv::Matx<double, 5, 5> KH = cv::Matx<double, 5, 5>::zeros();
  for (int i = 0; i < 5; ++i) {
    KH(i, 0) = K(i, 0);
    KH(i, 1) = K(i, 1);
  }
  P_ = (cv::Matx<double, 5, 5>::eye() - KH) * P_;
  P_ = 0.5 * (P_ + P_.t());
}

}  // namespace horizon::track
