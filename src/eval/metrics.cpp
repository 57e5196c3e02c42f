#include "horizon/eval.hpp"

#include "horizon/attitude.hpp"

#include <algorithm>
#include <cmath>

namespace horizon {

Line LineLabel::line(cv::Size size) const {
  const double b = offset * size.height;  // y = slope·x + b
  return Line::through({0.0, b}, {1.0, slope + b});
}

double hesse_rho(const Line& l) {
  const bool flip = l.b < 0 || (l.b == 0 && l.a < 0);
  return flip ? l.c : -l.c;  // a·x + b·y = −c = ρ
}

LineErrors line_errors(const Line& p, const Line& t, cv::Size s) {
  LineErrors e;
  double d = std::fabs(p.angle_deg() - t.angle_deg());
  e.angle_deg = std::min(d, 180.0 - d);
  e.rho_px = std::fabs(hesse_rho(p) - hesse_rho(t));
  e.rho_rel = e.rho_px / s.height;
  auto y_at = [](const Line& l, double x) {
    return std::fabs(l.b) > 1e-12 ? -(l.a * x + l.c) / l.b : std::numeric_limits<double>::infinity();
  };
  const double xl = 0, xr = s.width - 1;
  const double gl = std::fabs(y_at(p, xl) - y_at(t, xl)), gr = std::fabs(y_at(p, xr) - y_at(t, xr));
  e.hlw = std::max(gl, gr) / s.height;
  if (!std::isfinite(e.hlw)) e.hlw = std::numeric_limits<double>::infinity();
  e.pass = e.angle_deg < 5.0 && e.rho_rel < 0.05;
  return e;
}

double hlw_auc(const std::vector<double>& errors, double max_error) {
  if (errors.empty()) return 0;
  // ∫₀^max F(t) dt / max with F the empirical CDF: each frame contributes (max − e)/max.
  double sum = 0;
  for (double e : errors)
    if (std::isfinite(e) && e < max_error) sum += (max_error - std::max(0.0, e)) / max_error;
  return sum / double(errors.size());
}

double mask_iou(const cv::Mat& p, const cv::Mat& t) {
  if (p.size() != t.size() || p.type() != CV_8U || t.type() != CV_8U)
    throw Error("mask IoU: expected two 8-bit masks of one size");
  const double inter = cv::countNonZero(p & t), uni = cv::countNonZero(p | t);
  return uni > 0 ? inter / uni : 1.0;
}

double median_of(std::vector<double> v) { return percentile_of(std::move(v), 0.5); }

double percentile_of(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const size_t i = size_t(std::floor(pos));
  const double f = pos - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

}  // namespace horizon

namespace horizon {

AttitudeErrorStats attitude_error_stats(const std::vector<AttitudeSample>& s) {
  AttitudeErrorStats o;
  o.n = int(s.size());
  if (s.empty()) return o;
  double r2 = 0, rb = 0, p2 = 0, pb = 0, rm = 0, pm = 0;
  for (const auto& x : s) {
    const double dr = wrap_deg_180(x.estimate.roll_deg - x.truth.roll_deg);
    const double dp = x.estimate.pitch_deg - x.truth.pitch_deg;
    r2 += dr * dr;
    rb += dr;
    p2 += dp * dp;
    pb += dp;
    rm = std::max(rm, std::fabs(dr));
    pm = std::max(pm, std::fabs(dp));
  }
  const double n = double(s.size());
  o.roll_rmse = std::sqrt(r2 / n);
  o.roll_bias = rb / n;
  o.roll_max = rm;
  o.pitch_rmse = std::sqrt(p2 / n);
  o.pitch_bias = pb / n;
  o.pitch_max = pm;
  return o;
}

}  // namespace horizon
