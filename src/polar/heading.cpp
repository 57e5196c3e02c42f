// Heading from the sky's AoP field with tilt compensation (seed 001, Section 4, eq. 22).
#include "horizon/angles.hpp"
#include "horizon/attitude.hpp"
#include "horizon/polar.hpp"
#include "polar/sun_vector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace horizon {

namespace {
cv::Vec3d sun_ned(const SunPosition& s, double heading_deg) {
  // Sun direction in NED, azimuth relative to the body heading (the sun turned by −ψ).
  const double az = (s.azimuth_deg - heading_deg) * kRadPerDeg, el = s.elevation_deg * kRadPerDeg;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)};
}
}  // namespace

cv::Matx33d sky_R_body_cam() {
  // Columns: camera x → body −y (left), camera y → body −x (backward), camera z → body −z (up).
  return {0, -1, 0, -1, 0, 0, 0, 0, -1};
}

CameraModel sky_camera_from_hfov(cv::Size size, double hfov_deg) {
  CameraModel c = CameraModel::from_hfov(size, hfov_deg);
  c.R_body_cam = sky_R_body_cam();
  return c;
}

const char* heading_method_name(HeadingMethod method) { return method == HeadingMethod::kScan ? "scan" : "sun-vector"; }

void HeadingParams::validate() const {
  if (max_pixels < 10) throw Error("heading: max_pixels must be >= 10");
  if (!(min_dop >= 0 && min_dop < 1)) throw Error("heading: min_dop must be in [0, 1)");
  if (!(coarse_step_deg > 0 && coarse_step_deg <= 30)) throw Error("heading: coarse_step_deg must be in (0, 30]");
  if (!(max_sigma_deg > 0)) throw Error("heading: max_sigma_deg must be > 0");
  if (pixel_step < 1 || pixel_step > 16) throw Error("heading: pixel_step must be in [1, 16]");
}

namespace {

// Per pixel: v = the ray in the level frame without heading, a, b = v × the camera's x and y
// axes in that frame; measured (cos 2A, sin 2A) and the DoP weight.
struct Px {
  cv::Vec3d v, a, b;
  double c2, s2, w, dop;
};

int count_usable(const StokesImage& st, double min_dop) {
  const float lo = float(min_dop);
  int n = 0;
  for (int y = 0; y < st.valid.rows; ++y) {
    const uint8_t* ok = st.valid.ptr<uint8_t>(y);
    const float* dop = st.dop.ptr<float>(y);
    for (int x = 0; x < st.valid.cols; ++x) n += (ok[x] != 0) & (dop[x] >= lo);
  }
  return n;
}

// The usable pixels on an even grid (every `step`-th row and column), rotated into the level frame
// by `level` (seed 001 eq. 22 and its transfer matrix).
std::vector<Px> level_pixels(const StokesImage& st, const CameraModel& cam, const Attitude& level, int step,
                             double min_dop) {
  const cv::Matx33d Kinv = cam.K().inv();
  // Camera → level (ψ = 0).
  const cv::Matx33d M = rot_y(level.pitch_deg * kRadPerDeg) * rot_x(level.roll_deg * kRadPerDeg) * cam.R_body_cam;
  const cv::Vec3d m1(M(0, 0), M(1, 0), M(2, 0)), m2(M(0, 1), M(1, 1), M(2, 1));
  std::vector<Px> px;
  for (int y = 0; y < st.valid.rows; y += step)
    for (int x = 0; x < st.valid.cols; x += step) {
      if (!st.valid.at<uint8_t>(y, x)) continue;
      const double dop = st.dop.at<float>(y, x);
      if (dop < min_dop) continue;
      cv::Vec3d r = Kinv * cv::Vec3d(x, y, 1);
      r /= cv::norm(r);
      const cv::Vec3d v = M * r;
      // Measured doubled angle straight from the Stokes vector: (cos 2A, sin 2A) = (Q, U)/√(Q² + U²).
      const double q = st.Q.at<float>(y, x), u = st.U.at<float>(y, x), n = std::hypot(q, u);
      if (n <= 0) continue;
      // e_c.x = m1·(s × v) = s·(v × m1), e_c.y = s·(v × m2).
      px.push_back({v, v.cross(m1), v.cross(m2), q / n, u / n, dop, dop});
    }
  return px;
}

// Σ w·sin²(A_meas − A_model) / Σ w for the sun direction s.
double aop_cost(const std::vector<Px>& px, const cv::Vec3d& s) {
  double c = 0, ws = 0;
  for (const auto& q : px) {
    const double ex = s.dot(q.a), ey = s.dot(q.b), n2 = ex * ex + ey * ey;
    if (n2 < 1e-12) continue;
    const double cm = (ex * ex - ey * ey) / n2, sm = 2 * ex * ey / n2;
    c += q.w * 0.5 * (1 - (q.c2 * cm + q.s2 * sm));
    ws += q.w;
  }
  return ws > 0 ? c / ws : 1.0;
}

// The Rayleigh DoP pattern's misfit: the best δmax, then the residual sum of squares.
double dop_misfit(const std::vector<Px>& px, const cv::Vec3d& s) {
  double sxy = 0, sxx = 0;
  std::vector<double> model(px.size());
  for (size_t i = 0; i < px.size(); ++i) {
    const double cg = s.dot(px[i].v);
    model[i] = (1 - cg * cg) / (1 + cg * cg);
    sxy += model[i] * px[i].dop;
    sxx += model[i] * model[i];
  }
  const double k = sxx > 0 ? sxy / sxx : 0;
  double r = 0;
  for (size_t i = 0; i < px.size(); ++i) r += (px[i].dop - k * model[i]) * (px[i].dop - k * model[i]);
  return r;
}

// Golden-section search of the AoP cost within 1.5 coarse steps of h0.
double refine_heading(const std::vector<Px>& px, const SunPosition& sun, double h0, double coarse_step_deg) {
  double a = h0 - 1.5 * coarse_step_deg, b = h0 + 1.5 * coarse_step_deg;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = aop_cost(px, sun_ned(sun, c)), fd = aop_cost(px, sun_ned(sun, d));
  for (int it = 0; it < 40 && b - a > 2e-3; ++it) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = aop_cost(px, sun_ned(sun, c));
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = aop_cost(px, sun_ned(sun, d));
    }
  }
  return 0.5 * (a + b);
}

// The local minima of a coarse scan of ψ on every k-th pixel (about 300), best first.
std::vector<std::pair<double, double>> coarse_minima(const std::vector<Px>& px, const SunPosition& sun,
                                                     double coarse_step_deg) {
  std::vector<Px> few;
  const size_t k = std::max<size_t>(1, px.size() / 300);
  for (size_t i = 0; i < px.size(); i += k) few.push_back(px[i]);
  std::vector<std::pair<double, double>> scan;
  for (double h = 0; h < 360; h += coarse_step_deg) scan.emplace_back(aop_cost(few, sun_ned(sun, h)), h);
  const size_t n = scan.size();
  std::vector<std::pair<double, double>> local;
  for (size_t i = 0; i < n; ++i)
    if (scan[i].first <= scan[(i + n - 1) % n].first && scan[i].first <= scan[(i + 1) % n].first)
      local.push_back(scan[i]);
  std::sort(local.begin(), local.end());
  if (local.empty()) local.push_back(scan.front());
  return local;
}

// Coarse scan of ψ, the two best minima (≈ ψ and ψ + 180°) refined, and the DoP pattern to choose
// between them. Returns the heading in [0, 360) and the RMS AoP residual as an angle.
double fit_heading(const std::vector<Px>& px, const SunPosition& sun, double coarse_step_deg, double& residual_deg) {
  const auto local = coarse_minima(px, sun, coarse_step_deg);
  double best = refine_heading(px, sun, local[0].second, coarse_step_deg);
  // The runner-up about 180° away: decide by the DoP pattern (and the AoP cost).
  for (size_t i = 1; i < local.size(); ++i) {
    const double d = std::fabs(std::remainder(local[i].second - best, 360.0));
    if (d <= 150) continue;
    const double alt = refine_heading(px, sun, local[i].second, coarse_step_deg);
    const double c1 = aop_cost(px, sun_ned(sun, best)), c2 = aop_cost(px, sun_ned(sun, alt));
    const double d1 = dop_misfit(px, sun_ned(sun, best)), d2 = dop_misfit(px, sun_ned(sun, alt));
    if (c2 + 0.5 * d2 / px.size() < c1 + 0.5 * d1 / px.size()) best = alt;
    break;
  }
  // RMS of sin(A_meas − A_model) is √cost; as an angle:
  residual_deg = std::asin(std::min(1.0, std::sqrt(std::max(0.0, aop_cost(px, sun_ned(sun, best)))))) * kDegPerRad;
  return std::fmod(std::fmod(best, 360.0) + 360.0, 360.0);
}

// kScan: seed 001's fit on an even grid of about max_pixels pixels, compensated and not.
void scan_fit(const StokesImage& st, const CameraModel& cam, const SunPosition& sun, const Attitude& att,
              const HeadingParams& p, int n_valid, HeadingResult& out) {
  const int step = std::max(1, int(std::floor(std::sqrt(double(n_valid) / p.max_pixels))));
  const auto px_comp = level_pixels(st, cam, att, step, p.min_dop);
  const auto px_flat = level_pixels(st, cam, Attitude{0, 0}, step, p.min_dop);
  double r_flat = 0;
  out.heading_deg = fit_heading(px_comp, sun, p.coarse_step_deg, out.residual_deg);
  out.heading_uncompensated_deg = fit_heading(px_flat, sun, p.coarse_step_deg, r_flat);
  double dsum = 0;
  for (auto& q : px_comp) dsum += q.dop;
  out.dop = dsum / double(px_comp.size());
  out.pixels = int(px_comp.size());
}

}  // namespace

HeadingResult estimate_heading(const StokesImage& st, const CameraModel& cam_in, const SunPosition& sun,
                               const Attitude& att, const HeadingParams& p) {
  p.validate();
  HeadingResult out;
  out.sun = sun;
  if (!(sun.elevation_deg > 0)) {
    out.reason_code = Reason::kSunBelowHorizon;
    out.reason = "the sun is below the horizon (night): no skylight polarization pattern";
    return out;
  }
  if (st.aop_rad.empty()) throw Error("heading: empty Stokes image");
  const CameraModel cam = cam_in.scaled_to(st.aop_rad.size());
  const int n_valid = count_usable(st, p.min_dop);
  if (n_valid < 50) {
    out.reason_code = Reason::kTooFewPixels;
    out.reason = n_valid == 0 ? "no usable pixel (the sky is saturated, under-exposed or unpolarized)"
                              : "too few usable pixels (" + std::to_string(n_valid) + ")";
    return out;
  }
  // Every polarized pixel: the sun vector and the jackknife's σ (kScan keeps the σ, and its fit).
  thread_local polar::SunVectorWorkspace ws;
  polar::SunVectorParams sp;
  sp.min_dop = p.min_dop;
  sp.pixel_step = p.pixel_step;
  polar::SunVectorFit fit;
  polar::fit_sun_vector(st, cam, att, sun, sp, ws, fit);
  out.heading_sigma_deg = fit.valid ? fit.heading_sigma_deg : 180.0;
  if (p.method == HeadingMethod::kSunVector) {
    out.heading_deg = fit.heading_deg;
    out.heading_uncompensated_deg = fit.uncompensated_heading_deg;
    out.residual_deg = fit.residual_deg;
    out.sun_elevation_fitted_deg = fit.free_elevation_deg;
    out.dop = fit.dop;
    out.pixels = fit.pixels;
  } else {
    scan_fit(st, cam, sun, att, p, n_valid, out);
  }
  if (!fit.valid || out.heading_sigma_deg > p.max_sigma_deg) {
    out.reason_code = Reason::kHeadingUncertain;
    char b[160];
    std::snprintf(b, sizeof b, "heading 1 sigma %.2f deg > %.2f deg (sun at %.1f deg elevation)", out.heading_sigma_deg,
                  p.max_sigma_deg, sun.elevation_deg);
    out.reason = b;
    return out;
  }
  out.has_heading = true;
  return out;
}

}  // namespace horizon
