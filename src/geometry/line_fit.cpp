#include "geometry/line_fit.hpp"

#include <algorithm>
#include <cmath>

namespace horizon {

std::optional<Line> fit_line_tls(const std::vector<cv::Point2d>& pts) {
  if (pts.size() < 2) return std::nullopt;
  double mx = 0, my = 0;
  for (auto& p : pts) { mx += p.x; my += p.y; }
  mx /= double(pts.size());
  my /= double(pts.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (auto& p : pts) {
    const double dx = p.x - mx, dy = p.y - my;
    sxx += dx * dx; sxy += dx * dy; syy += dy * dy;
  }
  if (sxx + syy <= 1e-12) return std::nullopt;
  // Direction = principal eigenvector of the scatter matrix.
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  return Line::from_angle_point(angle, {mx, my});
}

Line orient_toward_mask(const Line& line, const cv::Mat& mask) {
  long long pos_n = 0, pos_sky = 0, neg_n = 0, neg_sky = 0;
  const int step = std::max(1, std::min(mask.cols, mask.rows) / 64);
  for (int y = 0; y < mask.rows; y += step) {
    const uint8_t* M = mask.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; x += step) {
      const bool sky = M[x] != 0;
      if (line.signed_distance({double(x), double(y)}) > 0) { ++pos_n; pos_sky += sky; }
      else { ++neg_n; neg_sky += sky; }
    }
  }
  const double fpos = pos_n ? double(pos_sky) / pos_n : 0, fneg = neg_n ? double(neg_sky) / neg_n : 0;
  return fpos >= fneg ? line : line.flipped();
}

double angle_diff_deg(double a, double b) {
  double d = std::fmod(std::fabs(a - b), 180.0);
  return std::min(d, 180.0 - d);
}

}  // namespace horizon
