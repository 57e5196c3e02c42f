#include "horizon/angles.hpp"
#include "horizon/types.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace horizon {

namespace {
Line normalised(double a, double b, double c) {
  const double n = std::hypot(a, b);
  if (!(n > 0) || !std::isfinite(n)) return {0, 0, 0};  // invalid: valid() is false
  return {a / n, b / n, c / n};
}
}  // namespace

Line Line::through(cv::Point2d p, cv::Point2d q) {
  // (p, 1) × (q, 1)
  return normalised(p.y - q.y, q.x - p.x, p.x * q.y - q.x * p.y);
}

Line Line::from_angle_point(double angle_rad, cv::Point2d pt) {
  const double dx = std::cos(angle_rad), dy = std::sin(angle_rad);
  return normalised(-dy, dx, dy * pt.x - dx * pt.y);
}

Line Line::oriented_toward(cv::Point2d sky) const { return signed_distance(sky) >= 0 ? *this : flipped(); }

double Line::angle_deg() const {
  return fold_deg_90(rad_to_deg(std::atan2(-a, b)));  // direction (b, −a)
}

Line Line::mapped(double sx, double tx, double sy, double ty) const {
  return normalised(a / sx, b / sy, c - a * tx / sx - b * ty / sy);
}

bool Line::valid() const {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c) && std::fabs(std::hypot(a, b) - 1) < 1e-6;
}

bool clip_to_image(const Line& l, cv::Size size, cv::Point2d& p1, cv::Point2d& p2) {
  if (!l.valid() || size.width <= 0 || size.height <= 0) return false;
  const double xmax = size.width - 1, ymax = size.height - 1;
  std::array<cv::Point2d, 4> hits;  // at most one per border; no allocation
  size_t n_hits = 0;
  auto add = [&](cv::Point2d p) {
    for (size_t i = 0; i < n_hits; ++i)
      if (std::hypot(hits[i].x - p.x, hits[i].y - p.y) < 1e-9) return;
    hits[n_hits++] = p;
  };
  const double eps = 1e-9;
  if (std::fabs(l.b) > eps) {  // x = 0 and x = xmax
    for (double x : {0.0, xmax}) {
      const double y = -(l.a * x + l.c) / l.b;
      if (y >= -eps && y <= ymax + eps) add({x, std::clamp(y, 0.0, ymax)});
    }
  }
  if (std::fabs(l.a) > eps) {  // y = 0 and y = ymax
    for (double y : {0.0, ymax}) {
      const double x = -(l.b * y + l.c) / l.a;
      if (x >= -eps && x <= xmax + eps) add({std::clamp(x, 0.0, xmax), y});
    }
  }
  if (n_hits < 2) return false;
  // The two hits farthest apart (a line through a corner yields duplicates).
  double best = -1;
  for (size_t i = 0; i < n_hits; ++i)
    for (size_t j = i + 1; j < n_hits; ++j) {
      const double d = std::hypot(hits[i].x - hits[j].x, hits[i].y - hits[j].y);
      if (d > best) {
        best = d;
        p1 = hits[i];
        p2 = hits[j];
      }
    }
  if (p1.x > p2.x || (p1.x == p2.x && p1.y > p2.y)) std::swap(p1, p2);  // left to right
  return best > 0;
}

}  // namespace horizon
