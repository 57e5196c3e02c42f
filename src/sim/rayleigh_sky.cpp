// A single-scattering Rayleigh sky for the polarization tests (seed 001, Sections 3–4).
#include "horizon/angles.hpp"
#include "horizon/attitude.hpp"
#include "horizon/polar.hpp"
#include "horizon/sim.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace horizon {

namespace {
// Cloud opacity in [0, 1] over the image: a smooth random field (a coarse grid of uniform noise,
// upsampled), cut at the quantile that leaves `cover` of the image cloudy, with soft edges.
cv::Mat cloud_opacity(cv::Size size, double cover, uint64_t seed) {
  cv::Mat coarse(7, 9, CV_32F), field;
  cv::RNG rng(seed * 7919 + 17);
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 1);
  cv::resize(coarse, field, size, 0, 0, cv::INTER_CUBIC);
  std::vector<float> v(field.begin<float>(), field.end<float>());
  const size_t k = std::min(v.size() - 1, size_t((1 - cover) * double(v.size())));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  const float cut = v[k];
  cv::Mat op(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const float t = std::clamp((field.at<float>(y, x) - cut) / 0.08f + 0.5f, 0.f, 1.f);
      op.at<float>(y, x) = t * t * (3 - 2 * t);  // smoothstep across the edge
    }
  return op;
}

// Multiple scattering's DoP factor for the ray r: lower toward the horizon, and zero at the
// neutral points 20° above the sun (Babinet), below it (Brewster) and above the antisun (Arago),
// rising to 1 within 15° of them.
double scattering_factor(const cv::Vec3d& r, const cv::Vec3d& s) {
  const double elev = std::asin(std::min(1.0, -r[2]));
  double f = 0.6 + 0.4 * std::sin(std::max(0.0, elev));
  const double sun_el = std::asin(std::min(1.0, -s[2])), az = std::atan2(s[1], s[0]);
  const double np_deg[3][2] = {
      {sun_el * kDegPerRad + 20, 0}, {sun_el * kDegPerRad - 20, 0}, {-sun_el * kDegPerRad + 20, 180}};
  for (const auto& np : np_deg) {
    const double e = np[0] * kRadPerDeg, a = az + np[1] * kRadPerDeg;
    const cv::Vec3d n(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), -std::sin(e));
    const double d = std::acos(std::clamp(n.dot(r), -1.0, 1.0)) * kDegPerRad;
    f *= std::min(1.0, d / 15.0);
  }
  return f;
}
// The light of the sky along the world ray r (sun at s), in the camera by R_wc: intensity, DoP and
// AoP (camera axes), under a cloud of opacity `cloud`.
struct SkyLight {
  double i, d, a;
};
SkyLight sky_light(const cv::Vec3d& r, const cv::Vec3d& s, const cv::Matx33d& R_wc, double cloud,
                   const RayleighSkyParams& p) {
  if (r[2] > 0) return {0.2 * p.brightness, 0, 0};  // below the horizon: dark ground, unpolarized
  const double cg = std::clamp(s.dot(r), -1.0, 1.0), elev = std::asin(std::min(1.0, -r[2]));
  double i = p.brightness * 0.5 * (1 + cg * cg) * (0.75 + 0.25 * std::sin(elev));  // Rayleigh phase, darker low
  double d = p.dop_max * (1 - cg * cg) / (1 + cg * cg), a = 0;
  const cv::Vec3d e = s.cross(r);
  const double n = cv::norm(e);
  if (n < 1e-12) {
    d = 0;
  } else {
    const cv::Vec3d ec = R_wc.t() * (e / n);
    a = std::atan2(ec[1], ec[0]);
  }
  if (p.multiple_scattering) d *= scattering_factor(r, s);
  // A cloud: brighter, and unpolarized by its opacity.
  i = (1 - cloud) * i + cloud * 1.4 * p.brightness;
  d *= 1 - cloud;
  if (p.sun_disc) {  // the disc saturates; its glare adds unpolarized light, diluting the DoP
    const double g = std::acos(cg) * kDegPerRad;
    const double glare = g < 0.27 ? 10 * p.brightness : p.brightness * 3 * std::exp(-g / 4);
    d *= i / (i + glare);
    i += glare;
  }
  return {i, d, a};
}
}  // namespace

PolarizerImages render_polarized_sky(const CameraModel& cam, const SunPosition& sun, double heading_deg,
                                     const Attitude& att, const RayleighSkyParams& p) {
  cam.validate("sky camera");
  const cv::Matx33d R_wc = rot_z(heading_deg * kRadPerDeg) * rot_y(att.pitch_deg * kRadPerDeg) *
                           rot_x(att.roll_deg * kRadPerDeg) * cam.R_body_cam;
  const cv::Matx33d Kinv = cam.K().inv();
  const double az = sun.azimuth_deg * kRadPerDeg, el = sun.elevation_deg * kRadPerDeg;
  const cv::Vec3d s(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el));  // NED
  const int W = cam.size.width, H = cam.size.height;
  PolarizerImages out;
  cv::Mat f[4];
  for (auto& m : f) m.create(H, W, CV_32F);
  const double angles[4] = {0, 45 * kRadPerDeg, 90 * kRadPerDeg, 135 * kRadPerDeg};
  double mean_I = 0;
  cv::Mat I(H, W, CV_32F), dop(H, W, CV_32F), aop(H, W, CV_32F);
  const cv::Mat clouds = p.cloud_cover > 0 ? cloud_opacity(cam.size, std::min(1.0, p.cloud_cover), p.seed) : cv::Mat();
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      cv::Vec3d rc = Kinv * cv::Vec3d(x, y, 1);
      rc /= cv::norm(rc);
      const cv::Vec3d r = R_wc * rc;
      const SkyLight l = sky_light(r, s, R_wc, clouds.empty() ? 0.0 : double(clouds.at<float>(y, x)), p);
      const double i = l.i, d = l.d, a = l.a;
      I.at<float>(y, x) = float(i);
      dop.at<float>(y, x) = float(d);
      aop.at<float>(y, x) = float(a);
      mean_I += i;
    }
  mean_I /= double(W) * H;
  // Per-image noise σ_n with √2·σ_n / I = dop_noise at the mean intensity.
  const double sigma = p.dop_noise * mean_I / std::sqrt(2.0);
  cv::RNG rng(p.seed * 2654435761ull + 1);
  for (int k = 0; k < 4; ++k) {
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        f[k].at<float>(y, x) = float(0.5 * I.at<float>(y, x) *
                                         (1 + dop.at<float>(y, x) * std::cos(2 * (aop.at<float>(y, x) - angles[k]))) +
                                     rng.gaussian(sigma));
  }
  f[0].convertTo(out.i0, CV_8U);
  f[1].convertTo(out.i45, CV_8U);
  f[2].convertTo(out.i90, CV_8U);
  f[3].convertTo(out.i135, CV_8U);
  out.mosaic.create(2 * H, 2 * W, CV_8U);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {  // IMX250MZR: row 0 = 90°, 45°; row 1 = 135°, 0°
      out.mosaic.at<uint8_t>(2 * y, 2 * x) = out.i90.at<uint8_t>(y, x);
      out.mosaic.at<uint8_t>(2 * y, 2 * x + 1) = out.i45.at<uint8_t>(y, x);
      out.mosaic.at<uint8_t>(2 * y + 1, 2 * x) = out.i135.at<uint8_t>(y, x);
      out.mosaic.at<uint8_t>(2 * y + 1, 2 * x + 1) = out.i0.at<uint8_t>(y, x);
    }
  return out;
}

}  // namespace horizon

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <random>

namespace horizon {

namespace {
// Whether the sun lies inside the frame, 10 % of the size from its border.
bool sun_in_frame(const CameraModel& cam, const SunPosition& sun, double heading_deg, const Attitude& att) {
  const cv::Matx33d R_wc = rot_z(heading_deg * kRadPerDeg) * rot_y(att.pitch_deg * kRadPerDeg) *
                           rot_x(att.roll_deg * kRadPerDeg) * cam.R_body_cam;
  const double az = sun.azimuth_deg * kRadPerDeg, el = sun.elevation_deg * kRadPerDeg;
  const cv::Vec3d s_c = R_wc.t() * cv::Vec3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el));
  if (s_c[2] <= 0) return false;
  const cv::Vec3d px = cam.K() * (s_c / s_c[2]);
  const double mx = 0.1 * cam.size.width, my = 0.1 * cam.size.height;
  return px[0] > mx && px[0] < cam.size.width - mx && px[1] > my && px[1] < cam.size.height - my;
}
}  // namespace

void simulate_sky_batch(const std::string& out_dir, const SkySimOptions& o) {
  if (o.rows < 1) throw Error("sky simulation: the number of rows must be >= 1");
  if (!(o.min_sun_elevation_deg > 0 && o.min_sun_elevation_deg <= o.max_sun_elevation_deg &&
        o.max_sun_elevation_deg <= 90))
    throw Error("sky simulation: the sun's elevation range must satisfy 0 < LO <= HI <= 90 degrees");
  namespace fs = std::filesystem;
  const fs::path root(out_dir);
  fs::create_directories(root / "images");
  const CameraModel cam = sky_camera_from_hfov(o.size, o.hfov_deg);
  cam.write_camera_info((root / "camera.yaml").string(), "sky_camera");
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::ofstream batch(root / "batch.csv"), truth(root / "truth.csv");
  if (!batch || !truth) throw Error(out_dir + ": cannot write batch.csv / truth.csv");
  batch << (o.mosaic ? "mosaic" : "i0,i45,i90,i135") << ",time_utc,lat_deg,lon_deg,roll_deg,pitch_deg\n";
  truth << "row,heading_deg,roll_deg,pitch_deg,sun_azimuth_deg,sun_elevation_deg\n";
  batch.precision(10);
  truth.precision(10);
  for (int i = 0; i < o.rows; ++i) {
    // A time and place with the sun in the wanted elevation band.
    UtcTime t;
    Observer obs;
    SunPosition sun;
    for (int tries = 0;; ++tries) {
      obs.lat_deg = -55 + 110 * u(rng);
      obs.lon_deg = -180 + 360 * u(rng);
      t = {2026, 1 + int(12 * u(rng)) % 12, 1 + int(28 * u(rng)) % 28, int(24 * u(rng)) % 24, int(60 * u(rng)) % 60, 0};
      sun = sun_position_erfa(t, obs);
      if (sun.elevation_deg >= o.min_sun_elevation_deg && sun.elevation_deg <= o.max_sun_elevation_deg) break;
      if (tries > 10000) throw Error("sky simulation: no time with the sun in the elevation band");
    }
    double heading = 360 * u(rng);
    Attitude att{o.max_tilt_deg * (2 * u(rng) - 1), o.max_tilt_deg * (2 * u(rng) - 1)};
    for (int tries = 0; o.sun_in_view && !sun_in_frame(cam, sun, heading, att); ++tries) {
      if (tries > 10000) throw Error("sky simulation: the sun cannot be put in view (raise the sun's elevation)");
      heading = 360 * u(rng);
      att = {o.max_tilt_deg * (2 * u(rng) - 1), o.max_tilt_deg * (2 * u(rng) - 1)};
    }
    RayleighSkyParams sp = o.sky;
    sp.sun_disc = sp.sun_disc || o.sun_in_view;
    sp.seed = o.seed * 1000 + uint64_t(i);
    const PolarizerImages im = render_polarized_sky(cam, sun, heading, att, sp);
    char name[64];
    if (o.mosaic) {
      std::snprintf(name, sizeof name, "images/row_%04d_mosaic.png", i);
      cv::imwrite((root / name).string(), im.mosaic);
      batch << name;
    } else {
      const cv::Mat* m[4] = {&im.i0, &im.i45, &im.i90, &im.i135};
      const char* tag[4] = {"0", "45", "90", "135"};
      for (int k = 0; k < 4; ++k) {
        std::snprintf(name, sizeof name, "images/row_%04d_%s.png", i, tag[k]);
        cv::imwrite((root / name).string(), *m[k]);
        batch << (k ? "," : "") << name;
      }
    }
    char ts[40];
    std::snprintf(ts, sizeof ts, "%04d-%02d-%02dT%02d:%02d:00Z", t.year, t.month, t.day, t.hour, t.minute);
    batch << ',' << ts << ',' << obs.lat_deg << ',' << obs.lon_deg << ',' << att.roll_deg << ',' << att.pitch_deg
          << '\n';
    truth << i << ',' << heading << ',' << att.roll_deg << ',' << att.pitch_deg << ',' << sun.azimuth_deg << ','
          << sun.elevation_deg << '\n';
  }
}

}  // namespace horizon
