#include "geometry/horizon_curve.hpp"

#include "geometry/line_fit.hpp"
#include "horizon/angles.hpp"

#include <cmath>
#include <tuple>
#include <utility>

namespace horizon {

namespace {
bool in_frame(cv::Point2d p, cv::Size s) {
  return p.x >= -0.5 && p.y >= -0.5 && p.x <= s.width - 0.5 && p.y <= s.height - 0.5;
}

// The total-least-squares line of a polyline taken as a curve, every unit of its length weighing
// the same (a lens that squeezes the frame's edges would otherwise weigh them more, its samples
// crowding there): each segment adds its length times its own mean and scatter, d·dᵀ/12 about
// its midpoint for the direction d.
struct ArcMoments {
  double length = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  void add(cv::Point2d p, cv::Point2d q) {
    const cv::Point2d m = 0.5 * (p + q), d = q - p;
    const double l = std::hypot(d.x, d.y);
    length += l;
    sx += l * m.x;
    sy += l * m.y;
    sxx += l * (m.x * m.x + d.x * d.x / 12);
    sxy += l * (m.x * m.y + d.x * d.y / 12);
    syy += l * (m.y * m.y + d.y * d.y / 12);
  }
  std::optional<Line> line() const {
    const double mx = sx / length, my = sy / length;
    const double cxx = sxx / length - mx * mx, cxy = sxy / length - mx * my, cyy = syy / length - my * my;
    if (cxx + cyy <= 1e-12) return std::nullopt;
    return Line::from_angle_point(0.5 * std::atan2(2 * cxy, cxx - cyy), {mx, my});
  }
};

// A horizontal basis for `up`: the optical axis made perpendicular to it (any perpendicular when
// the camera looks along the vertical), and the axis that completes the right-handed triad.
void horizontal_basis(const cv::Vec3d& up, cv::Vec3d& forward, cv::Vec3d& side) {
  cv::Vec3d w = cv::Vec3d(0, 0, 1) - up[2] * up;
  if (cv::norm(w) < 1e-9) w = cv::Vec3d(1, 0, 0) - up[0] * up;
  forward = w / cv::norm(w);
  side = up.cross(forward);
}
}  // namespace

std::optional<Line> horizon_curve_px(const cv::Vec3d& up_cam, double dip_rad, const CameraModel& cam, int samples,
                                     std::vector<cv::Point2d>& curve_px) {
  curve_px.clear();
  const double un = cv::norm(up_cam);
  if (!(un > 0) || samples < 2) return std::nullopt;
  const cv::Vec3d up = up_cam / un;
  cv::Vec3d fwd, side;
  horizontal_basis(up, fwd, side);
  const double cd = std::cos(dip_rad), sd = std::sin(dip_rad);
  const auto direction = [&](double c, double s) { return cd * (c * fwd + s * side) - sd * up; };
  const auto in_view = [&](double c, double s) -> std::optional<cv::Point2d> {
    const auto p = cam.project_ray(direction(c, s));
    return p && in_frame(*p, cam.size) ? p : std::nullopt;
  };
  // The frame's border between an azimuth in view (its pixel `last_in`) and one out of it: the last
  // pixel in view, by bisection, so that the curve ends on the border whatever the sampling.
  const auto border_point = [&](double az_in, double az_out, cv::Point2d last_in) {
    constexpr int kBisections = 8;
    for (int k = 0; k < kBisections; ++k) {
      const double az = 0.5 * (az_in + az_out);
      if (const auto q = in_view(std::cos(az), std::sin(az))) {
        az_in = az;
        last_in = *q;
      } else {
        az_out = az;
      }
    }
    return last_in;
  };
  // Azimuth az_i = −π + 2π·(i + ½)/samples, from behind the camera round to behind it; its cosine
  // and sine by rotation, one step at a time.
  const double step = 2 * kPi / samples, cs = std::cos(step), ss = std::sin(step);
  double c = std::cos(-kPi + 0.5 * step), s = std::sin(-kPi + 0.5 * step);
  double az_first = 0, az_last = 0;  // of the samples in view
  bool any_in = false, previous_in = false;
  ArcMoments arc;
  for (int i = 0; i < samples; ++i, std::tie(c, s) = std::make_pair(c * cs - s * ss, s * cs + c * ss)) {
    const double az = -kPi + (i + 0.5) * step;
    const auto p = in_view(c, s);
    if (i > 0 && p && !previous_in) curve_px.push_back(border_point(az, az - step, *p));  // entering the frame
    if (i > 0 && !p && previous_in) {                                                     // leaving it
      const cv::Point2d end = border_point(az - step, az, curve_px.back());
      arc.add(curve_px.back(), end);
      curve_px.push_back(end);
    }
    previous_in = p.has_value();
    if (!p) continue;
    if (i > 0) arc.add(curve_px.back(), *p);
    if (!any_in) az_first = az;
    any_in = true;
    az_last = az;
    curve_px.push_back(*p);
  }
  if (curve_px.size() < 2) return std::nullopt;
  const std::optional<Line> chord = arc.length > 0 ? arc.line() : fit_line_tls(curve_px);
  if (!chord) return std::nullopt;
  // The sky side at the middle of the curve: the pixel of a ray a little above it. The side is
  // taken from a direction, not from a pixel beside the chord: under a wide lens the curve bows
  // away from its chord by more than a few pixels.
  const double az_mid = 0.5 * (az_first + az_last);
  const cv::Vec3d mid = direction(std::cos(az_mid), std::sin(az_mid));
  const auto on = cam.project_ray(mid), above = cam.project_ray(mid + 0.01 * up);
  if (!on || !above) return std::nullopt;
  const cv::Point2d toward_sky = *above - *on;
  return chord->a * toward_sky.x + chord->b * toward_sky.y >= 0 ? *chord : chord->flipped();
}

std::optional<cv::Vec3d> ray_of_raw_pixel(const CameraModel& cam, cv::Point2d raw_px, cv::Point2d pinhole_px,
                                          double tolerance_px) {
  const cv::Vec3d ray((pinhole_px.x - cam.cx) / cam.fx, (pinhole_px.y - cam.cy) / cam.fy, 1.0);
  const auto back = cam.project_ray(ray);
  if (!back || cv::norm(*back - raw_px) > tolerance_px) return std::nullopt;
  return ray / cv::norm(ray);
}

namespace {
// ray_of_raw_pixel within half a pixel and 1 % of a pixel per pixel of radius (the inverse's
// convergence).
std::optional<cv::Vec3d> ray_of_pixel(const CameraModel& cam, cv::Point2d raw_px, cv::Point2d ideal_px) {
  return ray_of_raw_pixel(cam, raw_px, ideal_px, 0.5 + 0.01 * cv::norm(raw_px - cv::Point2d(cam.cx, cam.cy)));
}
}  // namespace

std::optional<cv::Vec3d> horizon_up_from_boundary(const std::vector<cv::Point2d>& boundary_px, const Line& line_px,
                                                  const CameraModel& cam, int min_rays) {
  if (boundary_px.empty()) return std::nullopt;
  const std::vector<cv::Point2d> ideal = cam.undistort_points(boundary_px);
  cv::Matx33d M = cv::Matx33d::zeros();
  int n = 0;
  for (size_t i = 0; i < boundary_px.size(); ++i) {
    const auto r = ray_of_pixel(cam, boundary_px[i], ideal[i]);
    if (!r) continue;
    M += (*r) * r->t();
    ++n;
  }
  if (n < min_rays) return std::nullopt;
  cv::Matx31d values;
  cv::Matx33d vectors;
  cv::eigen(M, values, vectors);                     // descending eigenvalues, eigenvectors in rows
  if (!(values(1) > 1e-9 * n)) return std::nullopt;  // the rays lie along one direction
  cv::Vec3d up(vectors(2, 0), vectors(2, 1), vectors(2, 2));
  // The side: rays 3 px toward the line's sky normal from every 8th boundary point, against the
  // rays of the points themselves.
  const cv::Point2d toward_sky(line_px.a, line_px.b);
  std::vector<cv::Point2d> raw, moved;
  for (size_t i = 0; i < boundary_px.size(); i += 8) {
    raw.push_back(boundary_px[i]);
    moved.push_back(boundary_px[i] + 3.0 * toward_sky);
  }
  const std::vector<cv::Point2d> ideal_raw = cam.undistort_points(raw), ideal_moved = cam.undistort_points(moved);
  double side = 0;
  for (size_t i = 0; i < raw.size(); ++i) {
    const auto a = ray_of_pixel(cam, raw[i], ideal_raw[i]), b = ray_of_pixel(cam, moved[i], ideal_moved[i]);
    if (a && b) side += up.dot(*b - *a);
  }
  if (side == 0) return std::nullopt;
  return side > 0 ? up : -up;
}

}  // namespace horizon
