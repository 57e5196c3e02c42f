#include "horizon/attitude.hpp"
#include "horizon/angles.hpp"

#include "geometry/line_fit.hpp"

#include <cmath>

namespace horizon {

cv::Matx33d rot_x(double r) {
  const double c = std::cos(r), s = std::sin(r);
  return {1, 0, 0, 0, c, -s, 0, s, c};
}
cv::Matx33d rot_y(double r) {
  const double c = std::cos(r), s = std::sin(r);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}
cv::Matx33d rot_z(double r) {
  const double c = std::cos(r), s = std::sin(r);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

cv::Vec3d up_in_camera(const Line& l, const CameraModel& cam) {
  const cv::Vec3d u = cam.K().t() * cv::Vec3d(l.a, l.b, l.c);  // u ∝ Kᵀ·l, sky side positive
  const double n = cv::norm(u);
  return n > 0 ? u / n : cv::Vec3d(0, 0, 0);
}

cv::Vec3d up_in_camera(const Attitude& att, const CameraModel& cam) {
  const double r = att.roll_deg * kRadPerDeg, p = att.pitch_deg * kRadPerDeg;
  // Up (−z of NED) in body FRD, from R_wb = Rz·Ry(p)·Rx(r): up_b = R_wbᵀ·(0, 0, −1).
  const cv::Vec3d up_b(std::sin(p), -std::sin(r) * std::cos(p), -std::cos(r) * std::cos(p));
  return cam.R_body_cam.t() * up_b;
}

namespace {
Attitude attitude_from_up(const cv::Vec3d& up_cam, const CameraModel& cam) {
  const cv::Vec3d up_b = cam.R_body_cam * up_cam;
  Attitude a;
  a.pitch_deg = std::asin(std::clamp(up_b[0], -1.0, 1.0)) * kDegPerRad;
  a.roll_deg = wrap_deg_180(std::atan2(-up_b[1], -up_b[2]) * kDegPerRad);
  return a;
}

Line line_from_up(const cv::Vec3d& u, const CameraModel& cam) {
  const cv::Vec3d l = cam.K().inv().t() * u;  // l ∝ K⁻ᵀ·u; a positive scale keeps the sky side
  const double n = std::hypot(l[0], l[1]);
  if (!(n > 1e-12)) return {0, 0, 0};  // horizon at infinity (looking straight up or down)
  return {l[0] / n, l[1] / n, l[2] / n};
}

// The optical axis (0, 0, 1) made perpendicular to `up` (unit); zero when it is along up.
cv::Vec3d level_view(const cv::Vec3d& up) {
  const cv::Vec3d w = cv::Vec3d(0, 0, 1) - up[2] * up;
  const double n = cv::norm(w);
  return n > 1e-9 ? w / n : cv::Vec3d(0, 0, 0);
}
}  // namespace

Attitude attitude_from_line(const Line& l, const CameraModel& cam) {
  return attitude_from_up(up_in_camera(l, cam), cam);
}

double horizon_dip_deg(double altitude_m, double k, double R) {
  if (!std::isfinite(altitude_m)) throw Error("horizon dip: the altitude must be finite");
  if (!(k >= 0 && k < 1)) throw Error("horizon dip: the refraction coefficient must be in [0, 1)");
  if (!(R > 0)) throw Error("horizon dip: the Earth's radius must be > 0");
  if (altitude_m <= 0) return 0.0;
  const double Re = R / (1.0 - k);
  // acos(Re / (Re + h)) = atan(sqrt(2·Re·h + h²) / Re), the latter exact for small h.
  return std::atan(std::sqrt(2.0 * Re * altitude_m + altitude_m * altitude_m) / Re) * kDegPerRad;
}

Line dipped_line_from_attitude(const Attitude& att, const CameraModel& cam, double dip_deg) {
  const cv::Vec3d u = up_in_camera(att, cam);
  const double d = dip_deg * kRadPerDeg;
  return line_from_up(std::cos(d) * u + std::sin(d) * level_view(u), cam);
}

namespace {
// The tangent model's inverse: ŵ' (the view made perpendicular to u') = −sin δ·u + cos δ·ŵ, so
// u = cos δ·u' − sin δ·ŵ'.
Attitude attitude_from_tangent(const Line& l, const CameraModel& cam, double dip_rad) {
  const cv::Vec3d u = up_in_camera(l, cam);  // the apparent up, u' = cos δ·u + sin δ·ŵ
  return attitude_from_up(std::cos(dip_rad) * u - std::sin(dip_rad) * level_view(u), cam);
}

// The line a fit across the image gives for the dipped horizon of an attitude: the total least
// squares line through the image of the cone of directions δ below the horizontal, where it
// crosses the frame. Empty when too little of it is in view.
std::optional<Line> cone_chord(const Attitude& att, const CameraModel& cam, double dip_rad) {
  const cv::Matx33d R_wc = rot_y(att.pitch_deg * kRadPerDeg) * rot_x(att.roll_deg * kRadPerDeg) * cam.R_body_cam;
  const cv::Vec3d f = R_wc * cv::Vec3d(0, 0, 1);
  const double az0 = std::atan2(f[1], f[0]);
  const cv::Matx33d K = cam.K(), R_cw = R_wc.t();
  std::vector<cv::Point2d> pts;
  for (int i = -170; i <= 170; ++i) {
    const double az = az0 + i * (kPi / 360.0);
    const cv::Vec3d dc =
        R_cw * cv::Vec3d(std::cos(dip_rad) * std::cos(az), std::cos(dip_rad) * std::sin(az), std::sin(dip_rad));
    if (dc[2] < 0.05) continue;
    const cv::Vec3d p = K * (dc / dc[2]);
    if (p[0] >= -0.5 && p[0] <= cam.size.width - 0.5 && p[1] >= -0.5 && p[1] <= cam.size.height - 0.5)
      pts.emplace_back(p[0], p[1]);
  }
  if (pts.size() < 5) return std::nullopt;
  return fit_line_tls(pts);
}
}  // namespace

Attitude attitude_from_dipped_line(const Line& l, const CameraModel& cam, double dip_deg) {
  const double d = dip_deg * kRadPerDeg;
  Attitude att = attitude_from_tangent(l, cam, d);
  if (d == 0 || cam.size.width <= 0) return att;
  // A line fitted across the frame is a chord of the dipped horizon's image, which curves away
  // from its tangent towards the frame's sides (by ≈ 9 % of the dip at 73° across): the chord
  // of the attitude found is matched to the observed line, twice.
  for (int it = 0; it < 2; ++it) {
    const std::optional<Line> chord = cone_chord(att, cam, d);
    if (!chord) break;
    const Line tangent = dipped_line_from_attitude(att, cam, dip_deg);
    const Line c = chord->a * tangent.a + chord->b * tangent.b >= 0 ? *chord : chord->flipped();
    const Line corrected{l.a + tangent.a - c.a, l.b + tangent.b - c.b, l.c + tangent.c - c.c};
    att = attitude_from_tangent(corrected, cam, d);
  }
  return att;
}

Line line_from_attitude(const Attitude& att, const CameraModel& cam) {
  return line_from_up(up_in_camera(att, cam), cam);
}

Line undistort_line(const Line& line_raw, const std::vector<cv::Point2d>& boundary_raw, const CameraModel& cam) {
  if (!cam.has_distortion() || boundary_raw.size() < 2) return line_raw;
  const auto ideal = cam.undistort_points(boundary_raw);
  auto fit = fit_line_tls(ideal);
  if (!fit) return line_raw;
  // Sky side: map a point 10 px into the sky (raw) to ideal coordinates.
  cv::Point2d foot(0, 0);
  for (auto& p : boundary_raw) foot += p;
  foot *= 1.0 / double(boundary_raw.size());
  const cv::Point2d sky_raw = foot + 10.0 * cv::Point2d(line_raw.a, line_raw.b);
  const auto sky_ideal = cam.undistort_points({sky_raw});
  return fit->oriented_toward(sky_ideal[0]);
}

double area_on_positive_side(const Line& l, cv::Size s) {
  // Sutherland–Hodgman clip of the image's pixel area [−½, W−½] × [−½, H−½] by the half-plane.
  const double x0 = -0.5, y0 = -0.5, x1 = s.width - 0.5, y1 = s.height - 0.5;
  std::vector<cv::Point2d> poly{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, out;
  for (size_t i = 0; i < poly.size(); ++i) {
    const cv::Point2d P = poly[i], Q = poly[(i + 1) % poly.size()];
    const double dp = l.signed_distance(P), dq = l.signed_distance(Q);
    if (dp >= 0) out.push_back(P);
    if ((dp >= 0) != (dq >= 0)) out.push_back(P + (Q - P) * (dp / (dp - dq)));
  }
  double area = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const auto& A = out[i];
    const auto& B = out[(i + 1) % out.size()];
    area += A.x * B.y - B.x * A.y;
  }
  return std::fabs(area) * 0.5;
}

Attitude attitude_paper_model(const Line& l, cv::Point2d c, cv::Size s, double vfov_deg) {
  Attitude a;
  if (std::fabs(l.b) < 1e-9) {  // eq. (4): x = d
    const double d = -l.c / l.a;
    a.roll_deg = c.x < d ? 90.0 : (c.x > d ? -90.0 : 90.0);
  } else {  // eq. (5): y = k·x + b
    const double k = -l.a / l.b, b = -l.c / l.b;
    const double theta = std::atan(k) * kDegPerRad;
    const double side = c.y - k * c.x - b;
    // sgn(0) is taken as +1 so that an upside-down level horizon gives 180 rather than 0.
    a.roll_deg = side < 0 ? -theta : -theta + (theta < 0 ? -180.0 : 180.0);
    a.roll_deg = wrap_deg_180(a.roll_deg);
  }
  const double S0 = double(s.width) * s.height, S1 = area_on_positive_side(l, s);
  a.pitch_deg = vfov_deg * (S1 - S0 / 2) / S0;  // eq. (6)
  return a;
}

MountingAngles mounting_angles_xyz(const cv::Matx33d& R_body_cam) {
  // Mounting error in body axes: R = R_body_cam·R_nominalᵀ = Rx(γ)·Ry(α)·Rz(δ), whose entries are
  // R02 = sin α, R12 = −sin γ cos α, R22 = cos γ cos α, R01 = −cos α sin δ, R00 = cos α cos δ.
  const cv::Matx33d R = R_body_cam * CameraModel::nominal_R_body_cam().t();
  MountingAngles m;
  m.pitch_deg = std::asin(std::clamp(R(0, 2), -1.0, 1.0)) * kDegPerRad;
  m.roll_deg = std::atan2(-R(1, 2), R(2, 2)) * kDegPerRad;
  m.yaw_deg = std::atan2(-R(0, 1), R(0, 0)) * kDegPerRad;
  return m;
}

Attitude rectify_paper(const Attitude& e, const MountingAngles& m) {
  return {wrap_deg_180(e.roll_deg - m.roll_deg), e.pitch_deg - m.pitch_deg};  // eq. (8)
}

}  // namespace horizon
