// A single-scattering Rayleigh sky for the polarization tests (seed 001, Sections 3–4).
#include "horizon/angles.hpp"
#include "horizon/attitude.hpp"
#include "horizon/polar.hpp"
#include "horizon/sim.hpp"

#include <cmath>

namespace horizon {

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
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      cv::Vec3d rc = Kinv * cv::Vec3d(x, y, 1);
      rc /= cv::norm(rc);
      const cv::Vec3d r = R_wc * rc;
      const double cg = std::clamp(s.dot(r), -1.0, 1.0);
      double i, d, a;
      if (r[2] > 0) {  // below the horizon: dark ground, unpolarized
        i = 0.2 * p.brightness;
        d = 0;
        a = 0;
      } else {
        const double elev = std::asin(std::min(1.0, -r[2]));
        i = p.brightness * 0.5 * (1 + cg * cg) * (0.75 + 0.25 * std::sin(elev));  // Rayleigh phase, darker low
        d = p.dop_max * (1 - cg * cg) / (1 + cg * cg);
        cv::Vec3d e = s.cross(r);
        const double n = cv::norm(e);
        if (n < 1e-12) {
          d = 0;
          a = 0;
        } else {
          const cv::Vec3d ec = R_wc.t() * (e / n);
          a = std::atan2(ec[1], ec[0]);
        }
      }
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

void simulate_sky_batch(const std::string& out_dir, const SkySimOptions& o) {
  if (o.rows < 1) throw Error("sky simulation: the number of rows must be >= 1");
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
    const double heading = 360 * u(rng);
    const Attitude att{o.max_tilt_deg * (2 * u(rng) - 1), o.max_tilt_deg * (2 * u(rng) - 1)};
    RayleighSkyParams sp = o.sky;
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
