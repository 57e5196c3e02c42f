#include "horizon/angles.hpp"
#include "horizon/attitude.hpp"
#include "horizon/csv.hpp"
#include "horizon/image.hpp"
#include "horizon/sim.hpp"

#include "geometry/horizon_curve.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace fs = std::filesystem;

namespace horizon {

void SceneParams::validate() const {
  if (!(altitude_m > 0) || !std::isfinite(altitude_m)) throw Error("scene: altitude_m must be > 0");
  if (!std::isfinite(visibility_m)) throw Error("scene: visibility_m must be finite");
  if (!(cloud_cover >= 0 && cloud_cover <= 1)) throw Error("scene: cloud_cover must be in [0, 1]");
  if (!(noise_sigma >= 0)) throw Error("scene: noise_sigma must be >= 0");
  if (!(brightness > 0)) throw Error("scene: brightness must be > 0");
  if (supersample < 1 || supersample > 8) throw Error("scene: supersample must be in [1, 8]");
  if (!(motion_blur_px >= 0 && motion_blur_px <= 200)) throw Error("scene: motion_blur_px must be in [0, 200]");
  if (!(earth_radius_m >= 0) || !std::isfinite(earth_radius_m)) throw Error("scene: earth_radius_m must be >= 0");
  if (!(refraction_k >= 0 && refraction_k < 1)) throw Error("scene: refraction_k must be in [0, 1)");
  if (surface != Surface::kLand && surface != Surface::kSea)
    throw Error("scene: unknown surface code " + std::to_string(int(surface)));
  if (sun_in_view && thermal) throw Error("scene: the sun in view is rendered in visible light only, not thermal");
  if (skyline != Skyline::kNone && skyline != Skyline::kTrees && skyline != Skyline::kBuildings &&
      skyline != Skyline::kHills)
    throw Error("scene: unknown skyline code " + std::to_string(int(skyline)));
}

const char* lens_name(Lens l) {
  switch (l) {
    case Lens::kPinhole: return "pinhole";
    case Lens::kWide: return "wide";
    case Lens::kFisheye: return "fisheye";
  }
  return "unknown";
}

CameraModel simulated_camera(cv::Size size, double hfov_deg, Lens lens) {
  CameraModel cam =
      lens == Lens::kFisheye ? CameraModel::fisheye_from_hfov(size, hfov_deg) : CameraModel::from_hfov(size, hfov_deg);
  if (lens == Lens::kWide) cam.dist = {-0.3, 0.1, 0, 0, 0};
  cam.validate("simulated camera");
  return cam;
}

const char* surface_name(Surface s) {
  switch (s) {
    case Surface::kLand: return "land";
    case Surface::kSea: return "sea";
  }
  return "unknown";
}

const char* skyline_name(Skyline k) {
  switch (k) {
    case Skyline::kNone: return "none";
    case Skyline::kTrees: return "trees";
    case Skyline::kBuildings: return "buildings";
    case Skyline::kHills: return "hills";
  }
  return "unknown";
}

void SimOptions::validate() const {
  if (frames < 1) throw Error("simulation: the number of frames must be >= 1");
  if (size.width < 16 || size.height < 16) throw Error("simulate: image size must be at least 16x16");
  if (!(max_roll_deg >= 0 && max_roll_deg <= 180)) throw Error("simulate: max roll must be in [0, 180]");
  if (!(max_pitch_deg >= 0 && max_pitch_deg <= 90)) throw Error("simulate: max pitch must be in [0, 90]");
  if (!(fps > 0)) throw Error("simulate: fps must be > 0");
  if (jpeg_quality < 0 || jpeg_quality > 100) throw Error("simulation: JPEG quality must be in [0, 100]");
  if (jpeg_quality > 0 && scene.thermal)
    throw Error("simulation: thermal frames are 16-bit and written as PNG (no JPEG quality)");
  scene.validate();
}

namespace {

// Integer hash → [0, 1).
inline double hash01(int64_t x, int64_t y, uint64_t seed) {
  uint64_t h = seed ^ (uint64_t(x) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(y) * 0xC2B2AE3D27D4EB4Full);
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ull;
  h ^= h >> 33;
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

inline double value_noise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = int64_t(fx), iy = int64_t(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const double a = hash01(ix, iy, seed), b = hash01(ix + 1, iy, seed);
  const double c = hash01(ix, iy + 1, seed), d = hash01(ix + 1, iy + 1, seed);
  return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
}

inline double fbm(double x, double y, uint64_t seed, int octaves) {
  double s = 0, amp = 0.5, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    s += amp * value_noise(x, y, seed + uint64_t(o) * 1013);
    norm += amp;
    x *= 2.03;
    y *= 2.03;
    amp *= 0.5;
  }
  return s / norm;
}

struct Rgb {
  double b, g, r;
};
inline Rgb mix(const Rgb& p, const Rgb& q, double t) {
  return {p.b + (q.b - p.b) * t, p.g + (q.g - p.g) * t, p.r + (q.r - p.r) * t};
}

// Field colours (BGR): grass, forest, bare soil, stubble, crops, fallow, dark forest.
const Rgb kPalette[] = {{0.15, 0.36, 0.24}, {0.11, 0.27, 0.18}, {0.18, 0.29, 0.37}, {0.24, 0.44, 0.50},
                        {0.16, 0.40, 0.30}, {0.25, 0.32, 0.34}, {0.09, 0.22, 0.16}};

Rgb ground_colour(double n, double e, uint64_t seed) {
  // Fields: a jittered grid of parcels, one palette colour each, with in-field variation.
  const double w = 0.25 * (fbm(n / 300.0, e / 300.0, seed + 7, 2) - 0.5);
  const int64_t cn = int64_t(std::floor(n / 70.0 + w)), ce = int64_t(std::floor(e / 50.0 - w));
  const int idx = int(hash01(cn, ce, seed + 99) * 7.0) % 7;
  const Rgb base = kPalette[idx];
  // Texture at three scales: patches (9 m), bushes and furrows (1.5 m), grain (0.4 m).
  const double v = 0.62 + 0.4 * fbm(n / 9.0, e / 9.0, seed + 3, 3) + 0.3 * value_noise(n / 1.5, e / 1.5, seed + 5) +
                   0.18 * value_noise(n / 0.4, e / 0.4, seed + 6) - 0.2;
  return {base.b * v, base.g * v, base.r * v};
}

// The sky and haze colours of a scene: a camera exposed for the ground sees the sky bright, pale
// at the horizon and blue at the zenith.
struct SceneColours {
  Rgb zenith, horizon, cloud;
  double beta;          // Koschmieder extinction 3.912 / visibility (1/m), 0 without haze
  double ground_light;  // the ground's illumination relative to daylight
};

// Dusk: the sun below the horizon lights the sky's lower part orange, its upper part a deep
// blue, clouds from below, and leaves the ground in a twilight a tenth of the day's.
SceneColours scene_colours(const SceneParams& sc) {
  const double beta = sc.visibility_m > 0 ? 3.912 / sc.visibility_m : 0.0;
  if (sc.dusk) return {Rgb{0.30, 0.16, 0.10}, Rgb{0.30, 0.52, 0.80}, Rgb{0.32, 0.36, 0.55}, beta, 0.12};
  return {sc.overcast ? Rgb{0.70, 0.70, 0.70} : Rgb{0.92, 0.66, 0.42},
          sc.overcast ? Rgb{0.84, 0.84, 0.84} : Rgb{0.97, 0.91, 0.86},
          sc.overcast ? Rgb{0.86, 0.86, 0.86} : Rgb{0.96, 0.96, 0.96}, beta, 1.0};
}

// The clutter ring's distance, metres.
double clutter_distance_m(Skyline k) {
  return k == Skyline::kHills ? 3000.0 : (k == Skyline::kBuildings ? 400.0 : 300.0);
}

// The clutter's top at the world azimuth `az` (radians), metres above the ground. Noise is taken
// on the ring itself (x = D·cos az, y = D·sin az), so the profile is continuous all around.
double clutter_height_m(double az, const SceneParams& sc) {
  const double D = clutter_distance_m(sc.skyline);
  const double x = D * std::cos(az), y = D * std::sin(az);
  switch (sc.skyline) {
    case Skyline::kTrees: {
      if (value_noise(x / 120.0, y / 120.0, sc.seed + 71) < 0.22) return 0.0;  // a clearing
      // Crowns every ~6 m along the ring, each 8–25 m tall and 3–6 m in radius, rounded on top.
      const double s = (az + kPi) * D, spacing = 6.0;
      const int64_t i0 = int64_t(std::floor(s / spacing));
      double top = 0.0;
      for (int64_t i = i0 - 1; i <= i0 + 1; ++i) {
        const double c = (double(i) + 0.5 + 0.6 * (hash01(i, 1, sc.seed + 73) - 0.5)) * spacing;
        const double r = 3.0 + 3.0 * hash01(i, 2, sc.seed + 73), h = 8.0 + 17.0 * hash01(i, 3, sc.seed + 73);
        const double u = (s - c) / r;
        if (std::fabs(u) < 1.0) top = std::max(top, h - 0.35 * r * u * u * 4.0);
      }
      return top;
    }
    case Skyline::kBuildings: {
      const double w = 10.0 + 30.0 * hash01(int64_t(std::floor((az + kPi) * D / 40.0)), 3, sc.seed + 79);
      const int64_t block = int64_t(std::floor((az + kPi) * D / w));
      if (hash01(block, 5, sc.seed + 83) < 0.2) return 0.0;  // a gap
      return 6.0 + 34.0 * hash01(block, 7, sc.seed + 89);
    }
    case Skyline::kHills: return 30.0 + 120.0 * fbm(x / 900.0, y / 900.0, sc.seed + 97, 3);
    case Skyline::kNone: break;
  }
  return 0.0;
}

// Whether the ray d (NED) meets the clutter before the ground or the sky; its colour if so.
bool clutter_along(const cv::Vec3d& d, const SceneParams& sc, const SceneColours& k, Rgb* colour) {
  if (sc.skyline == Skyline::kNone) return false;
  const double D = clutter_distance_m(sc.skyline), horiz = std::hypot(d[0], d[1]);
  if (horiz < 1e-9) return false;
  if (d[2] > 1e-9 && sc.altitude_m / d[2] * horiz < D) return false;  // the ground is nearer
  const double az = std::atan2(d[1], d[0]);
  const double z = sc.altitude_m - D * d[2] / horiz;  // height of the ray above the ground at D
  const double top = clutter_height_m(az, sc);
  if (z >= top) return false;
  if (colour) {
    const double n = fbm(D * az / 3.0, z / 3.0, sc.seed + 101, 3);
    Rgb c = sc.skyline == Skyline::kTrees       ? Rgb{0.10 + 0.06 * n, 0.22 + 0.10 * n, 0.12 + 0.05 * n}
            : sc.skyline == Skyline::kBuildings ? Rgb{0.35 + 0.25 * n, 0.37 + 0.25 * n, 0.40 + 0.25 * n}
                                                : Rgb{0.22 + 0.08 * n, 0.38 + 0.10 * n, 0.33 + 0.08 * n};
    *colour = mix(k.horizon, c, std::exp(-k.beta * D));
  }
  return true;
}

// The Earth along the unit world ray d (NED) from the scene's altitude: the range to it, metres,
// or −1 when the ray passes above it. A sphere of the effective radius R / (1 − k) whose centre
// lies (R' + h) below the camera (c = (0, 0, R' + h)): |t·d − c| = R' at
// t = d·c − sqrt((d·c)² − (2R'h + h²)). earth_radius_m = 0: the flat plane, t = h / d_z.
double earth_range_m(const cv::Vec3d& d, const SceneParams& sc) {
  const double h = sc.altitude_m;
  if (sc.earth_radius_m <= 0) return d[2] > 1e-9 ? h / d[2] : -1.0;
  if (d[2] <= 0) return -1.0;
  const double R = sc.earth_radius_m / (1.0 - sc.refraction_k), b = d[2] * (R + h);
  const double disc = b * b - (2.0 * R * h + h * h);
  if (disc < 0) return -1.0;
  return (2.0 * R * h + h * h) / (b + std::sqrt(disc));  // the smaller root, without cancellation
}

// The cloud layer 1500 m up along the ray d: its cover (0–1, before any fading) and the range
// to it, metres; cover 0 where the ray is too low to meet it.
struct CloudHit {
  double cover = 0, range_m = 0;
};
CloudHit cloud_along(const cv::Vec3d& d, cv::Point2d ne, const SceneParams& sc) {
  if (!(sc.cloud_cover > 0 && -d[2] > 0.015)) return {};
  const double t = 1500.0 / -d[2];
  const double cn = fbm((ne.x + t * d[0]) / 900.0, (ne.y + t * d[1]) / 900.0, sc.seed + 51, 5);
  return {std::clamp((cn - (1.0 - sc.cloud_cover)) * 6.0, 0.0, 1.0), t};
}

// Sky: gradient with elevation, clouds on a layer 1500 m up.
Rgb sky_colour(const cv::Vec3d& d, cv::Point2d ne, const SceneParams& sc, const SceneColours& k) {
  const double elev = std::asin(std::clamp(-d[2], -1.0, 1.0));
  Rgb c = mix(k.horizon, k.zenith, std::pow(std::max(0.0, elev) / (kPi / 2), 0.55));
  const CloudHit cloud = cloud_along(d, ne, sc);
  if (cloud.cover > 0) {
    const double a = cloud.cover * std::exp(-k.beta * 0.2 * cloud.range_m);  // far clouds fade into the haze
    c = mix(c, k.cloud, a * 0.85);
  }
  return c;
}

// The sea at a point: the incidence cosine on the local wave facet and the ray mirrored in it.
// Facet slopes ~0.1 rad from waves of a few metres. A facet that would mirror the ray downwards
// faces away and is hidden at grazing angles; the one seen there is its mirror image, which faces
// the camera (so the far sea mirrors sky from above the horizon).
struct SeaHit {
  double cos_incidence;
  cv::Vec3d reflected;
};
SeaHit sea_hit(const cv::Vec3d& d, double n_m, double e_m, uint64_t seed) {
  const double sx = 0.35 * (fbm(n_m / 7.0, e_m / 11.0, seed + 131, 3) - 0.5);
  const double sy = 0.35 * (fbm(n_m / 11.0, e_m / 7.0, seed + 137, 3) - 0.5);
  cv::Vec3d n(-sx, -sy, -1.0);  // up (−z) tilted by the slopes
  n /= cv::norm(n);
  double dn = d.dot(n);  // < 0: the ray comes down onto the facet
  cv::Vec3d r = d - 2.0 * dn * n;
  if (r[2] > -1e-3) {
    n = cv::Vec3d(sx, sy, -1.0) / cv::norm(cv::Vec3d(sx, sy, -1.0));
    dn = d.dot(n);
    r = d - 2.0 * dn * n;
    r[2] = std::min(r[2], -1e-3);
  }
  return {std::clamp(-dn, 0.0, 1.0), r / cv::norm(r)};
}

// The colour seen along the unit world ray d (NED) from `ne` at the scene's altitude.
Rgb ray_colour(const cv::Vec3d& d, cv::Point2d ne, const SceneParams& sc, const SceneColours& k) {
  Rgb clutter;
  if (clutter_along(d, sc, k, &clutter)) return clutter;
  const double t = earth_range_m(d, sc);
  if (t < 0) return sky_colour(d, ne, sc, k);
  // The ground or the sea, faded by the haze along the range.
  const double n = ne.x + t * d[0], e = ne.y + t * d[1];
  Rgb g;
  if (sc.surface == Surface::kSea) {
    const SeaHit s = sea_hit(d, n, e, sc.seed);
    const double fresnel = 0.02 + 0.98 * std::pow(1.0 - s.cos_incidence, 5.0);  // Schlick, water
    g = mix(Rgb{0.17, 0.13, 0.05}, sky_colour(s.reflected, ne, sc, k), fresnel);
  } else {
    g = ground_colour(n, e, sc.seed);
    g = {g.b * k.ground_light, g.g * k.ground_light, g.r * k.ground_light};
  }
  return mix(k.horizon, g, std::exp(-k.beta * t));
}

// Thermal infrared (8–14 µm), in radiance relative to a black body at the air's temperature
// (L ∝ T⁴ over this small range). Air at 288 K. A clear sky's emissivity in the 8–14 µm window
// rises from 0.35 at the zenith (≈ 222 K) to 0.93 at the horizon (≈ 283 K) as the path through
// the water vapour lengthens, most of the rise within ~10° of the horizon:
// ε = 0.35 + 0.58·exp(−elevation / 8°). Clouds (279 K) are warmer than the clear sky above them.
constexpr double kAirK = 288.15;
inline double radiance(double T_k) { return std::pow(T_k / kAirK, 4.0); }

// Overcast (`overcast`): a deck of stratus whose base, 1500 m up, is a black body at the air's
// temperature less the lapse rate's 6.5 K/km; the moist air under it emits along the ray with
// an optical depth of 0.25 at the zenith (1 − exp(−0.25 / sin(elevation))) at its mean
// temperature, 5 K under the ground's air. So the sky warms from ≈ 279 K overhead to the
// sub-cloud air's ≈ 283 K at the horizon, with far less range than a clear sky's.
double overcast_sky_radiance(double el_rad) {
  const double eps_air = 1.0 - std::exp(-0.25 / std::max(std::sin(el_rad), 1e-3));
  return eps_air * radiance(kAirK - 5.0) + (1.0 - eps_air) * radiance(kAirK - 6.5 * 1.5);
}

double sky_radiance(const cv::Vec3d& d, cv::Point2d ne, const SceneParams& sc) {
  const double el_rad = std::asin(std::clamp(-d[2], 0.0, 1.0));
  if (sc.overcast) return overcast_sky_radiance(el_rad);
  const double el_deg = el_rad * kDegPerRad;
  const double eps = 0.35 + 0.58 * std::exp(-el_deg / 8.0);
  double L = eps;  // the air's emission along the path
  const CloudHit cloud = cloud_along(d, ne, sc);
  if (cloud.cover > 0) {
    const double a = cloud.cover * std::exp(-2e-5 * cloud.range_m);
    L += a * 0.85 * (radiance(kAirK - 9.0) - L);
  }
  return L;
}

// Land: a temperature per field (bare soil warmest, forest coolest) with texture.
double land_radiance(double n, double e, uint64_t seed) {
  static const double kFieldK[] = {3.0, 0.5, 8.0, 6.0, 2.0, 5.0, 0.0};  // above the air, as kPalette
  const double w = 0.25 * (fbm(n / 300.0, e / 300.0, seed + 7, 2) - 0.5);
  const int64_t cn = int64_t(std::floor(n / 70.0 + w)), ce = int64_t(std::floor(e / 50.0 - w));
  const int idx = int(hash01(cn, ce, seed + 99) * 7.0) % 7;
  const double tex =
      2.5 * (fbm(n / 9.0, e / 9.0, seed + 3, 3) - 0.5) + 1.2 * (value_noise(n / 1.5, e / 1.5, seed + 5) - 0.5);
  return radiance(kAirK + kFieldK[idx] + tex);
}

// The radiance along the unit world ray d: clutter, land or sea, or the sky, and the air's own
// emission along the path (transmittance exp(−β·t), the haze's extinction in the infrared a fifth
// of the visible's, with a floor for water vapour).
double ray_radiance(const cv::Vec3d& d, cv::Point2d ne, const SceneParams& sc) {
  const double beta = 1.5e-5 + (sc.visibility_m > 0 ? 0.2 * 3.912 / sc.visibility_m : 0.0);
  if (clutter_along(d, sc, SceneColours{}, nullptr)) {
    const double D = clutter_distance_m(sc.skyline) / std::max(1e-6, std::hypot(d[0], d[1]));
    const double dT = sc.skyline == Skyline::kBuildings ? 4.0 : (sc.skyline == Skyline::kTrees ? 0.5 : 2.0);
    const double tau = std::exp(-beta * D);
    return tau * radiance(kAirK + dT) + (1.0 - tau);
  }
  const double t = earth_range_m(d, sc);
  if (t < 0) return sky_radiance(d, ne, sc);
  const double n = ne.x + t * d[0], e = ne.y + t * d[1];
  double L;
  if (sc.surface == Surface::kSea) {
    // Water's emissivity ≈ 0.98 up to ~50° from the normal, falling to 0 at grazing; the rest is
    // the mirrored sky. The sea is 4 K warmer than the air (a night or a cold air mass).
    const SeaHit s = sea_hit(d, n, e, sc.seed);
    const double theta = std::acos(s.cos_incidence) / (kPi / 2), eps = 0.98 * (1.0 - std::pow(theta, 14.0));
    L = eps * radiance(kAirK + 4.0 + 0.4 * (value_noise(n / 3.0, e / 3.0, sc.seed + 141) - 0.5)) +
        (1.0 - eps) * sky_radiance(s.reflected, ne, sc);
  } else {
    L = land_radiance(n, e, sc.seed);
  }
  const double tau = std::exp(-beta * t);
  return tau * L + (1.0 - tau);
}

// A linear motion blur of `length_px` along the image direction `angle_rad`: the exposure
// integrates the scene along the motion (a normalised anti-aliased line kernel).
void motion_blur(cv::Mat& img, double length_px, double angle_rad) {
  const int size = 2 * int(std::ceil(0.5 * length_px)) + 1;
  cv::Mat kernel = cv::Mat::zeros(size * 8, size * 8, CV_32F);  // drawn at 8× and reduced
  const cv::Point2d c(0.5 * kernel.cols, 0.5 * kernel.rows),
      h(4.0 * length_px * std::cos(angle_rad), 4.0 * length_px * std::sin(angle_rad));
  cv::line(kernel, c - h, c + h, cv::Scalar(1.0), 8, cv::LINE_AA);
  cv::resize(kernel, kernel, {size, size}, 0, 0, cv::INTER_AREA);
  kernel /= std::max(1e-9, cv::sum(kernel)[0]);
  cv::filter2D(img, img, -1, kernel, {-1, -1}, 0, cv::BORDER_REFLECT);
}

// Ideal (undistorted) coordinates of every sub-sample (S × S per pixel), then of every pixel centre.
std::vector<cv::Point2d> sample_points(const CameraModel& cam, int S) {
  const int W = cam.size.width, H = cam.size.height;
  std::vector<cv::Point2d> sub;
  sub.reserve(size_t(W) * H * S * S + size_t(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int j = 0; j < S; ++j)
        for (int i = 0; i < S; ++i) sub.emplace_back(x + (i + 0.5) / S - 0.5, y + (j + 0.5) / S - 0.5);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) sub.emplace_back(x, y);
  if (cam.has_distortion()) sub = cam.undistort_points(sub);
  return sub;
}

}  // namespace

namespace {
// The rays of one frame in world axes (NED) for ideal pixel coordinates.
struct RayMap {
  cv::Matx33d R_wc, Kinv;
  cv::Vec3d operator()(const cv::Point2d& p) const {
    const cv::Vec3d dw = R_wc * (Kinv * cv::Vec3d(p.x, p.y, 1.0));
    return dw / cv::norm(dw);
  }
};

// The mean over each pixel's S × S sub-samples of f(ray), as an H × W image of `Channels` floats.
template <int Channels, typename F>
cv::Mat integrate_pixels(cv::Size size, int S, const std::vector<cv::Point2d>& sub, const RayMap& ray, F f) {
  cv::Mat img(size, CV_32FC(Channels));
  size_t k = 0;
  for (int y = 0; y < size.height; ++y) {
    float* row = img.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      cv::Vec<double, Channels> acc = cv::Vec<double, Channels>::all(0.0);
      for (int s = 0; s < S * S; ++s, ++k) acc += f(ray(sub[k]));
      for (int c = 0; c < Channels; ++c) row[x * Channels + c] = float(acc[c] / double(S * S));
    }
  }
  return img;
}

// The sun for a frame: the ray of a pixel drawn from the seed among those that see sky 0.5–20°
// above the horizontal; false when no such pixel is found.
bool draw_sun(const CameraModel& cam, const RayMap& ray, const SceneParams& sc, const SceneColours& k,
              cv::Vec3d& sun_ned, cv::Point2d& sun_px) {
  for (int i = 0; i < 4000; ++i) {
    const cv::Point2d p(hash01(int64_t(sc.seed), 2 * i, 211) * (cam.size.width - 1),
                        hash01(int64_t(sc.seed), 2 * i + 1, 211) * (cam.size.height - 1));
    const cv::Point2d ideal = cam.has_distortion() ? cam.undistort_points({p})[0] : p;
    const cv::Vec3d d = ray(ideal);
    const double elev_deg = std::asin(std::clamp(-d[2], -1.0, 1.0)) / kRadPerDeg;
    if (elev_deg < 0.5 || elev_deg > 20.0 || earth_range_m(d, sc) >= 0 || clutter_along(d, sc, k, nullptr)) continue;
    sun_ned = d;
    sun_px = p;
    return true;
  }
  return false;
}

// The sun's light in the camera, in the image's units (255 = white), added to `img` (CV_32FC3):
// the disc (0.27° in radius) far above white, the lens's glare around it as a function of the
// angle θ from the sun, g·(3·exp(−θ/2°) + 0.25 / (1 + (θ/5°)²)), and 3–5 flare ghosts.
void add_sun(cv::Mat& img, const CameraModel& cam, const std::vector<cv::Point2d>& centres, const RayMap& ray,
             const SceneParams& sc, const SceneColours& k) {
  cv::Vec3d sun;
  cv::Point2d sun_px;
  if (!draw_sun(cam, ray, sc, k, sun, sun_px)) return;
  auto u = [&](int i) { return hash01(int64_t(sc.seed), i, 223); };
  const double g = 0.6 + 0.6 * u(0);                                                        // the lens's glare
  const cv::Vec3d tint = sc.dusk ? cv::Vec3d(0.55, 0.8, 1.0) : cv::Vec3d(0.92, 0.97, 1.0);  // BGR
  const double scale = 255.0 * sc.brightness;
  struct Ghost {
    cv::Point2d at;
    double radius_px, level;
    cv::Vec3d colour;
  };
  std::vector<Ghost> ghosts;
  const cv::Point2d centre(0.5 * (cam.size.width - 1), 0.5 * (cam.size.height - 1));
  for (int i = 0, n = 3 + int(u(1) * 3); i < n; ++i) {
    const double t = -1.4 + 2.0 * u(10 + i);  // along the line sun → centre → beyond
    const cv::Vec3d colour(0.5 + 0.5 * u(20 + i), 0.5 + 0.5 * u(30 + i), 0.5 + 0.5 * u(40 + i));
    ghosts.push_back({centre + (sun_px - centre) * t, (0.02 + 0.07 * u(50 + i)) * cam.size.width,
                      g * (0.03 + 0.07 * u(60 + i)), colour});
  }
  size_t c = 0;
  for (int y = 0; y < img.rows; ++y) {
    cv::Vec3f* row = img.ptr<cv::Vec3f>(y);
    for (int x = 0; x < img.cols; ++x, ++c) {
      const double theta_deg = std::acos(std::clamp(ray(centres[c]).dot(sun), -1.0, 1.0)) / kRadPerDeg;
      double level = theta_deg < 0.27 ? 40.0 : 0.0;
      level += g * (3.0 * std::exp(-theta_deg / 2.0) + 0.25 / (1.0 + (theta_deg / 5.0) * (theta_deg / 5.0)));
      cv::Vec3d add = tint * level;
      for (const Ghost& gh : ghosts) {
        const double r = cv::norm(cv::Point2d(x, y) - gh.at) / gh.radius_px;
        if (r < 1.0) add += gh.colour * (gh.level * (r < 0.85 ? 1.0 : (1.0 - r) / 0.15));
      }
      row[x] += cv::Vec3f(add * scale);
    }
  }
}

// Thermal radiance to 16-bit counts: 8000 at the air's radiance, 3000 per unit of relative radiance
// (≈ 40 counts per K), with temporal noise and a column pattern as a microbolometer has.
cv::Mat thermal_counts(const cv::Mat& L, const SceneParams& sc) {
  cv::Mat counts = 8000.0 + 3000.0 * (L - 1.0);
  cv::RNG rng(sc.seed * 7919 + 17);
  if (sc.noise_sigma > 0) {
    cv::Mat noise(L.size(), CV_32F), column(1, L.cols, CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, sc.noise_sigma);
    rng.fill(column, cv::RNG::NORMAL, 0.0, 0.75 * sc.noise_sigma);
    counts += noise + cv::repeat(column, L.rows, 1);
  }
  cv::Mat raw16;
  counts.convertTo(raw16, CV_16U);  // saturating
  return raw16;
}
}  // namespace

// Azimuths at which the true horizon's curve is traced under a distorting lens: every 0.25°.
constexpr int kTruthCurveSamples = 1440;

// The dip of the scene's visible horizon below the horizontal, degrees (0 over the flat plane).
double scene_dip_deg(const SceneParams& sc) {
  return sc.earth_radius_m > 0 ? horizon_dip_deg(sc.altitude_m, sc.refraction_k, sc.earth_radius_m) : 0.0;
}

RenderedFrame render_forward(const CameraModel& cam, const Attitude& att, double yaw_deg, cv::Point2d ne,
                             const SceneParams& sc) {
  sc.validate();
  cam.validate("simulated camera");
  const int W = cam.size.width, H = cam.size.height, S = sc.supersample;
  const cv::Matx33d R_wb =
      rot_z(yaw_deg * kRadPerDeg) * rot_y(att.pitch_deg * kRadPerDeg) * rot_x(att.roll_deg * kRadPerDeg);
  const RayMap ray{R_wb * cam.R_body_cam, cam.K().inv()};
  const SceneColours colours = scene_colours(sc);
  const std::vector<cv::Point2d> sub = sample_points(cam, S);

  RenderedFrame out;
  cv::Mat img = sc.thermal ? integrate_pixels<1>(cam.size, S, sub, ray,
                                                 [&](const cv::Vec3d& d) {
                                                   return cv::Vec<double, 1>(ray_radiance(d, ne, sc) * sc.brightness);
                                                 })
                           : integrate_pixels<3>(cam.size, S, sub, ray, [&](const cv::Vec3d& d) {
                               const Rgb c = ray_colour(d, ne, sc, colours);
                               return cv::Vec3d(c.b, c.g, c.r) * (255.0 * sc.brightness);
                             });
  out.sky_mask.create(H, W, CV_8U);
  size_t k = size_t(W) * H * S * S;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x, ++k) {
      const cv::Vec3d d = ray(sub[k]);
      out.sky_mask.at<uint8_t>(y, x) = earth_range_m(d, sc) < 0 && !clutter_along(d, sc, colours, nullptr) ? 255 : 0;
    }

  if (sc.sun_in_view) add_sun(img, cam, {sub.begin() + long(W) * H * S * S, sub.end()}, ray, sc, colours);
  if (sc.motion_blur_px > 0) motion_blur(img, sc.motion_blur_px, kPi * hash01(int64_t(sc.seed), 11, 113));
  if (sc.thermal) {
    out.raw16 = thermal_counts(img, sc);
    out.bgr = to_bgr8(out.raw16, "thermal frame");
  } else {
    if (sc.noise_sigma > 0) {
      cv::Mat noise(H, W, CV_32FC3);
      cv::RNG rng(sc.seed * 7919 + 17);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, sc.noise_sigma);
      img += noise;
    }
    img.convertTo(out.bgr, CV_8UC3);  // saturating
  }
  const double dip = scene_dip_deg(sc);
  out.horizon = dipped_line_from_attitude(att, cam, dip);
  if (cam.has_distortion()) {
    // The lens bends the horizon: the frame shows the curve of the cone δ below the horizontal,
    // wherever the lens maps it, and a straight label is that curve's chord.
    std::vector<cv::Point2d> curve;
    const auto chord = horizon_curve_px(up_in_camera(att, cam), dip * kRadPerDeg, cam, kTruthCurveSamples, curve);
    out.horizon_raw = chord.value_or(Line{0, 0, 0});
    out.has_horizon = chord.has_value();
    return out;
  }
  out.horizon_raw = out.horizon;
  cv::Point2d p1, p2;
  out.has_horizon = out.horizon.valid() && clip_to_image(out.horizon, cam.size, p1, p2);
  return out;
}

void write_truth_csv(const std::string& path, const std::vector<SimTruth>& rows) {
  std::ofstream f(path);
  if (!f) throw Error(path + ": cannot write");
  f.precision(10);
  f << "frame,filename,t_s,roll_deg,pitch_deg,yaw_deg,altitude_m,has_horizon,x1,y1,x2,y2\n";
  for (const auto& r : rows) {
    f << r.frame << ',' << r.filename << ',' << r.t_s << ',' << r.attitude.roll_deg << ',' << r.attitude.pitch_deg
      << ',' << r.yaw_deg << ',' << r.altitude_m << ',' << (r.has_horizon ? 1 : 0) << ',';
    if (r.has_horizon)
      f << r.p1.x << ',' << r.p1.y << ',' << r.p2.x << ',' << r.p2.y;
    else
      f << ",,,";
    f << '\n';
  }
}

namespace {
// One rendered frame into the dataset layout: images/, masks/sky/ and its label.csv row
// (y = slope·x + offset·H; a vertical line is written with a very steep slope).
void write_frame(const fs::path& root, int index, const RenderedFrame& fr, SimTruth& t, std::ofstream& labels,
                 int jpeg_quality) {
  char name[64];
  std::snprintf(name, sizeof name, "frame_%06d.png", index);
  const std::string mask_name = name;
  if (jpeg_quality > 0) std::snprintf(name, sizeof name, "frame_%06d.jpg", index);
  t.filename = name;
  t.has_horizon = fr.has_horizon;
  t.horizon = fr.horizon_raw;
  if (t.has_horizon) clip_to_image(fr.horizon_raw, fr.bgr.size(), t.p1, t.p2);
  if (jpeg_quality > 0)
    cv::imwrite((root / "images" / name).string(), fr.bgr, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
  else
    cv::imwrite((root / "images" / name).string(), fr.raw16.empty() ? fr.bgr : fr.raw16);
  cv::imwrite((root / "masks" / "sky" / mask_name).string(), fr.sky_mask);
  labels << name << ',' << (t.has_horizon ? 1 : 0) << ',';
  if (t.has_horizon) {
    const Line& l = fr.horizon_raw;
    const double b = std::fabs(l.b) > 1e-9 ? l.b : std::copysign(1e-9, l.b);
    labels << -l.a / b << ',' << (-l.c / b) / fr.bgr.rows << '\n';
  } else {
    labels << ",\n";
  }
}

// The fraction of the image above the true horizon for an attitude (0 or 1 without a horizon).
double sky_fraction(const CameraModel& cam, const Attitude& att) {
  const Line l = line_from_attitude(att, cam);
  const double area = double(cam.size.area());
  if (!l.valid()) return up_in_camera(att, cam)[2] < 0 ? 1.0 : 0.0;  // looking up or down the vertical
  return area_on_positive_side(l, cam.size) / area;
}

// Where the horizon of an attitude lies in the frame: whether it crosses the frame, and the
// fraction of the frame above it. Under a pinhole, the horizontal's line (the views of earlier
// versions). Under a distorting lens, the visible horizon exactly as render_forward traces it,
// `dip_deg` below the horizontal, and the fraction counts the rays of a grid of raw pixels that
// point above it.
class ViewOfHorizon {
 public:
  ViewOfHorizon(const CameraModel& cam, double dip_deg) : cam_(cam), dip_rad_(dip_deg * kRadPerDeg) {
    if (!cam.has_distortion()) return;
    constexpr int kStep = 4;  // pixels between grid points
    std::vector<cv::Point2d> raw;
    for (int y = kStep / 2; y < cam.size.height; y += kStep)
      for (int x = kStep / 2; x < cam.size.width; x += kStep) raw.emplace_back(x, y);
    for (const cv::Point2d& p : cam.undistort_points(raw))
      rays_.emplace_back((p.x - cam.cx) / cam.fx, (p.y - cam.cy) / cam.fy, 1.0);
  }
  struct Sky {
    bool crosses = false;
    double fraction = 0;
  };
  Sky operator()(const Attitude& a) const {
    Sky s;
    if (rays_.empty()) {
      cv::Point2d p1, p2;
      const Line l = line_from_attitude(a, cam_);
      s.crosses = l.valid() && clip_to_image(l, cam_.size, p1, p2);
      s.fraction = sky_fraction(cam_, a);
      return s;
    }
    const cv::Vec3d up = up_in_camera(a, cam_);
    s.crosses = horizon_curve_px(up, dip_rad_, cam_, kTruthCurveSamples, curve_).has_value();
    const double sin_dip = std::sin(dip_rad_);
    size_t above = 0;
    for (const cv::Vec3d& r : rays_) above += r.dot(up) > -sin_dip * cv::norm(r);
    s.fraction = double(above) / double(rays_.size());
    return s;
  }

 private:
  CameraModel cam_;
  double dip_rad_;
  std::vector<cv::Vec3d> rays_;  // distorting lens: the ray of each grid pixel (z = 1)
  mutable std::vector<cv::Point2d> curve_;
};

// Roll and pitch for one frame of the set. The random views draw exactly what earlier versions
// drew, so that a seed renders the same set (and so do the other views under a pinhole).
Attitude draw_attitude(const SimOptions& o, const ViewOfHorizon& view, const CameraModel& cam, int frame,
                       std::mt19937_64& rng, std::uniform_real_distribution<double>& u) {
  if (o.views == Views::kRandom) {
    const double roll = o.max_roll_deg * u(rng);
    return {roll, o.max_pitch_deg * u(rng)};
  }
  const bool thin = o.views == Views::kThinSky;
  for (int tries = 0; tries < 100000; ++tries) {
    const double roll = thin ? o.max_roll_deg * u(rng) : 180.0 * u(rng);
    const double pitch = thin ? -0.5 * cam.vfov_deg() * (1.0 + 0.5 * (u(rng) + 1.0)) + 1.0 : 90.0 * u(rng);
    const Attitude a{roll, pitch};
    const ViewOfHorizon::Sky s = view(a);
    if (thin && s.crosses && s.fraction >= 0.02 && s.fraction <= 0.10) return a;
    if (!thin && !s.crosses && (frame % 2 == 0 ? s.fraction == 0.0 : s.fraction == 1.0))
      return a;  // ground-only, sky-only
  }
  throw Error("simulation: found no attitude for the requested views");
}

// Bars around the sensor's image that make a 16:9 frame: their total from the aspect ratio, the
// split between the two sides and the colour drawn once per set.
struct Bars {
  int left = 0, right = 0, top = 0, bottom = 0;
  cv::Scalar colour;
};

Bars letterbox_bars(cv::Size sensor, uint64_t seed) {
  std::mt19937_64 rng(seed * 7777 + 5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Bars b;
  const double target = 16.0 / 9.0, aspect = double(sensor.width) / sensor.height;
  const double split = 0.3 + 0.4 * u(rng);
  if (aspect < target) {  // pillarbox
    const int total = std::max(2, int(std::lround(sensor.height * target)) - sensor.width);
    b.left = int(std::lround(split * total));
    b.right = total - b.left;
  } else {  // letterbox
    const int total = std::max(2, int(std::lround(sensor.width / target)) - sensor.height);
    b.top = int(std::lround(split * total));
    b.bottom = total - b.top;
  }
  const bool black = u(rng) < 0.7;
  const double v = black ? 16 * u(rng) : 40 + 160 * u(rng);
  b.colour = black ? cv::Scalar(v, v, v) : cv::Scalar(v, v * (0.8 + 0.4 * u(rng)), v * (0.8 + 0.4 * u(rng)));
  return b;
}

void pad_frame(RenderedFrame& fr, const Bars& b) {
  cv::copyMakeBorder(fr.bgr, fr.bgr, b.top, b.bottom, b.left, b.right, cv::BORDER_CONSTANT, b.colour);
  cv::copyMakeBorder(fr.sky_mask, fr.sky_mask, b.top, b.bottom, b.left, b.right, cv::BORDER_CONSTANT, 0);
  if (fr.horizon.valid()) fr.horizon = fr.horizon.mapped(1.0, b.left, 1.0, b.top);
  if (fr.horizon_raw.valid()) fr.horizon_raw = fr.horizon_raw.mapped(1.0, b.left, 1.0, b.top);
}

// The rendered sensor as its camera file describes it: the lens, and the band, which tells the
// detector the sky's side (SpectralBand).
CameraModel sensor_camera(const SimOptions& o) {
  CameraModel cam = simulated_camera(o.size, o.hfov_deg, o.lens);
  if (o.scene.thermal) cam.band = SpectralBand::kThermal;
  return cam;
}

CameraModel padded_camera(CameraModel cam, const Bars& b) {
  cam.size = {cam.size.width + b.left + b.right, cam.size.height + b.top + b.bottom};
  cam.cx += b.left;
  cam.cy += b.top;
  return cam;
}

// What a flight's OSD reads out at one frame.
struct OsdReadout {
  double t_s = 0, altitude_m = 0, speed_m_s = 0;
  double battery_used() const { return std::min(1.0, t_s / 600.0); }  // share of a 10-minute pack
};

// An FPV on-screen display inside `area`: a few readouts in one of the Hershey fonts (white or
// yellow, with or without a dark outline), a crosshair at the centre, a battery gauge and a
// recording dot, placed at random near the edges. The layout, the font and the ink come from
// `seed`. Without `live` the readouts' values are drawn from it too (a frame of its own); with it
// they are the flight's at that frame, so that over a video only the digits change, as a real
// OSD's do.
void draw_osd(cv::Mat& bgr, cv::Rect area, uint64_t seed, const OsdReadout* live = nullptr) {
  std::mt19937_64 rng(seed * 31337 + 11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int fonts[] = {cv::FONT_HERSHEY_SIMPLEX, cv::FONT_HERSHEY_PLAIN, cv::FONT_HERSHEY_DUPLEX,
                       cv::FONT_HERSHEY_COMPLEX_SMALL};
  const int font = fonts[size_t(u(rng) * 4) % 4];
  const double scale = (0.35 + 0.35 * u(rng)) * area.height / 300.0 * (font == cv::FONT_HERSHEY_PLAIN ? 1.6 : 1.0);
  const cv::Scalar ink = u(rng) < 0.6 ? cv::Scalar(255, 255, 255) : cv::Scalar(60, 240, 250);
  const bool outline = u(rng) < 0.5;
  const int thick = std::max(1, int(std::lround(area.height / 300.0)));
  char text[6][24];
  std::snprintf(text[0], sizeof text[0], "%.1fV", 10 + 6 * u(rng));
  std::snprintf(text[1], sizeof text[1], "ALT %dm", int(400 * u(rng)));
  std::snprintf(text[2], sizeof text[2], "%02d:%02d", int(10 * u(rng)), int(60 * u(rng)));
  std::snprintf(text[3], sizeof text[3], "SPD %d", int(120 * u(rng)));
  std::snprintf(text[4], sizeof text[4], "RSSI %d", int(100 * u(rng)));
  std::snprintf(text[5], sizeof text[5], "%dmAh", int(3000 * u(rng)));
  if (live) {  // the same draws were taken above, so the layout below is the seed's
    const double used = live->battery_used();
    std::snprintf(text[0], sizeof text[0], "%.1fV", 16.8 - 2.4 * used);
    std::snprintf(text[1], sizeof text[1], "ALT %dm", int(std::lround(live->altitude_m)));
    std::snprintf(text[2], sizeof text[2], "%02d:%02d", int(live->t_s / 60) % 100, int(live->t_s) % 60);
    std::snprintf(text[3], sizeof text[3], "SPD %d", int(std::lround(3.6 * live->speed_m_s)));
    std::snprintf(text[4], sizeof text[4], "RSSI %d", 90 - int(live->t_s) % 7);
    std::snprintf(text[5], sizeof text[5], "%dmAh", int(3000 * used));
  }
  for (const auto& t : text) {
    if (u(rng) < 0.25) continue;
    const bool top = u(rng) < 0.5;
    const int x = area.x + int((0.03 + 0.75 * u(rng)) * area.width);
    const int y = area.y + int((top ? 0.06 + 0.12 * u(rng) : 0.84 + 0.12 * u(rng)) * area.height);
    if (outline) cv::putText(bgr, t, {x, y}, font, scale, {0, 0, 0}, thick + 2, cv::LINE_AA);
    cv::putText(bgr, t, {x, y}, font, scale, ink, thick, cv::LINE_AA);
  }
  const cv::Point c(area.x + area.width / 2, area.y + area.height / 2);
  const int r = area.height / 20;
  cv::line(bgr, c - cv::Point(2 * r, 0), c - cv::Point(r / 2, 0), ink, thick, cv::LINE_AA);
  cv::line(bgr, c + cv::Point(r / 2, 0), c + cv::Point(2 * r, 0), ink, thick, cv::LINE_AA);
  cv::line(bgr, c - cv::Point(0, r), c - cv::Point(0, r / 3), ink, thick, cv::LINE_AA);
  cv::circle(bgr, c, std::max(1, r / 6), ink, cv::FILLED, cv::LINE_AA);
  const cv::Rect gauge(area.x + int(0.05 * area.width), area.y + int(0.22 * area.height), area.width / 14,
                       area.height / 40 + 2);
  cv::rectangle(bgr, gauge, ink, thick);
  const double drawn_charge = u(rng);  // drawn either way, so that the stream stays the seed's
  const double charge = live ? 1 - live->battery_used() : drawn_charge;
  cv::rectangle(bgr, {gauge.x, gauge.y, int(gauge.width * charge), gauge.height}, ink, cv::FILLED);
  if (u(rng) < 0.6)
    cv::circle(bgr, {area.x + area.width - area.width / 12, area.y + area.height / 12}, std::max(2, area.height / 60),
               {30, 30, 230}, cv::FILLED, cv::LINE_AA);
}

// A rendered frame as a recorder writes it: padded by the bars and with the OSD drawn over the
// sensor's image, where the options ask for them (an 8-bit frame then, its counts dropped).
void record_frame(RenderedFrame& fr, const SimOptions& o, const Bars& bars, uint64_t osd_seed,
                  const OsdReadout* live = nullptr) {
  if (o.letterbox) pad_frame(fr, bars);
  if (o.osd) draw_osd(fr.bgr, {bars.left, bars.top, o.size.width, o.size.height}, osd_seed, live);
  if (o.letterbox || o.osd) fr.raw16.release();
}

}  // namespace

std::vector<SimTruth> simulate_dataset(const std::string& out_dir, const SimOptions& o) {
  o.validate();
  const CameraModel cam = sensor_camera(o);  // throws before anything is written
  const fs::path root(out_dir);
  fs::create_directories(root / "images");
  fs::create_directories(root / "masks" / "sky");
  const Bars bars = o.letterbox ? letterbox_bars(o.size, o.seed) : Bars{};
  const CameraModel frame_cam = o.letterbox ? padded_camera(cam, bars) : cam;
  frame_cam.write_camera_info((root / "camera.yaml").string());
  const ViewOfHorizon view(cam, scene_dip_deg(o.scene));
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<SimTruth> rows;
  std::ofstream labels(root / "label.csv");
  if (!labels) throw Error(out_dir + ": cannot write label.csv");
  labels.precision(12);
  labels << "filename,has_horizon,slope,offset\n";
  for (int i = 0; i < o.frames; ++i) {
    SimTruth t;
    t.frame = i;
    t.t_s = i / o.fps;
    t.attitude = draw_attitude(o, view, cam, i, rng, u);
    t.yaw_deg = 180.0 * u(rng);
    t.altitude_m = o.scene.altitude_m;
    const cv::Point2d ne(2000.0 * u(rng), 2000.0 * u(rng));
    SceneParams sc = o.scene;
    sc.seed = o.scene.seed * 1000003ull + uint64_t(i);
    RenderedFrame fr = render_forward(cam, t.attitude, t.yaw_deg, ne, sc);
    record_frame(fr, o, bars, sc.seed);
    write_frame(root, i, fr, t, labels, o.jpeg_quality);
    rows.push_back(t);
  }
  write_truth_csv((root / "truth.csv").string(), rows);
  return rows;
}

}  // namespace horizon

namespace horizon {

std::vector<SimTruth> read_truth_csv(const std::string& path) {
  const CsvTable t = read_csv(path, "truth file");
  static const char* kHead[] = {"frame", "filename", "t_s", "roll_deg", "pitch_deg"};
  for (int i = 0; i < 5; ++i)
    if (t.header.size() <= size_t(i) || t.header[size_t(i)] != kHead[i])
      throw Error(path + ": not a horizon truth.csv");
  std::vector<SimTruth> out;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    auto num = [&](int c) { return std::stod(t.cell(i, c)); };
    SimTruth s;
    try {
      s.frame = std::stoi(t.cell(i, 0));
      s.filename = t.cell(i, 1);
      s.t_s = num(2);
      s.attitude = {num(3), num(4)};
      s.yaw_deg = num(5);
      s.altitude_m = num(6);
      s.has_horizon = t.cell(i, 7) == "1";
      if (s.has_horizon) {
        s.p1 = {num(8), num(9)};
        s.p2 = {num(10), num(11)};
      }
    } catch (const std::exception&) { throw Error(path + ": malformed row '" + t.raw(i) + "'"); }
    out.push_back(s);
  }
  return out;
}

}  // namespace horizon

namespace horizon {

void FlightOptions::validate() const {
  if (frames < 1 || !(fps > 0)) throw Error("flight: frames must be >= 1 and fps > 0");
  if (!(turbulence_deg >= 0) || !(speed_m_s > 0) || !(imu_rate_hz > 0) || !(gyro_noise_deg_s >= 0))
    throw Error("flight: turbulence, speed, IMU rate and gyro noise must be positive");
  if (!(turbulence_band_hz[0] > 0 && turbulence_band_hz[1] >= turbulence_band_hz[0]))
    throw Error("flight: the turbulence band must be LO,HI with 0 < LO <= HI (Hz)");
  for (const auto& g : gaps)
    if (!(g.duration_s > 0)) throw Error("flight: a gap needs a positive duration");
}

namespace {
struct Trajectory {
  const FlightOptions& o;
  double pr1, pr2, pp1, pp2;
  double tf[2][8], tp[2][8], ta[2];
  explicit Trajectory(const FlightOptions& opt) : o(opt) {
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> ph(0, 2 * kPi), fr(o.turbulence_band_hz[0], o.turbulence_band_hz[1]);
    pr1 = ph(rng);
    pr2 = ph(rng);
    pp1 = ph(rng);
    pp2 = ph(rng);
    for (int a = 0; a < 2; ++a) {
      for (int i = 0; i < 8; ++i) {
        tf[a][i] = fr(rng);
        tp[a][i] = ph(rng);
      }
      ta[a] = o.turbulence_deg / std::sqrt(8 * 0.5);  // RMS of eight unit sinusoids = 2
    }
  }
  double turbulence(int a, double t) const {
    double s = 0;
    for (int i = 0; i < 8; ++i) s += std::sin(2 * kPi * tf[a][i] * t + tp[a][i]);
    return ta[a] * s;
  }
  double gap_pitch(double t) const {
    double p = 0;
    for (const auto& g : o.gaps) {
      const double r = o.gap_ramp_s, t0 = g.start_s - r, t1 = g.start_s + g.duration_s + r;
      if (t <= t0 || t >= t1) continue;
      double w = 1;
      if (t < g.start_s)
        w = 0.5 - 0.5 * std::cos(kPi * (t - t0) / r);
      else if (t > g.start_s + g.duration_s)
        w = 0.5 + 0.5 * std::cos(kPi * (t - g.start_s - g.duration_s) / r);
      p += w * g.pitch_deg;
    }
    return p;
  }
  // Roll and pitch (deg) at t.
  Attitude at(double t) const {
    Attitude a;
    a.roll_deg =
        o.roll_amplitude_deg * (0.75 * std::sin(2 * kPi * t / 6.0 + pr1) + 0.25 * std::sin(2 * kPi * t / 2.3 + pr2)) +
        turbulence(0, t);
    a.pitch_deg =
        o.pitch_amplitude_deg * (0.7 * std::sin(2 * kPi * t / 5.0 + pp1) + 0.3 * std::sin(2 * kPi * t / 1.9 + pp2)) +
        turbulence(1, t) + gap_pitch(t);
    return a;
  }
  double yaw_rate_rad_s(double t) const {  // coordinated turn: ψ̇ = g·tan φ / v
    return 9.81 * std::tan(deg_to_rad(at(t).roll_deg)) / o.speed_m_s;
  }
};
}  // namespace

std::vector<SimTruth> flight_trajectory(const FlightOptions& o, std::vector<cv::Point2d>* ne_out,
                                        std::vector<FlightImu>* imu) {
  o.validate();
  const Trajectory tr(o);
  std::mt19937_64 rng(o.seed * 7 + 3);
  std::normal_distribution<double> noise(0.0, deg_to_rad(o.gyro_noise_deg_s));
  const double t_end = (o.frames - 1) / o.fps;
  const double dt = 1.0 / o.imu_rate_hz;
  // Integrate yaw and position on the IMU grid; sample frames on the way.
  double yaw = std::uniform_real_distribution<double>(-kPi, kPi)(rng), n = 0, e = 0, t = 0;
  std::vector<SimTruth> rows;
  int next_frame = 0;
  const double h = 1e-4;  // central differences for the Euler-angle rates
  while (next_frame < o.frames) {
    const double tf = next_frame / o.fps;
    if (t + 1e-12 >= tf) {
      SimTruth s;
      s.frame = next_frame;
      s.t_s = tf;
      s.attitude = tr.at(tf);
      s.yaw_deg = wrap_deg_180(yaw / kRadPerDeg);
      s.altitude_m = o.altitude_m;
      rows.push_back(s);
      if (ne_out) ne_out->emplace_back(n, e);
      ++next_frame;
    }
    if (imu && t <= t_end + 1e-9) {
      const Attitude a = tr.at(t), a1 = tr.at(t + h), a0 = tr.at(t - h);
      const double phi = a.roll_deg * kRadPerDeg, theta = a.pitch_deg * kRadPerDeg;
      const double phid = (a1.roll_deg - a0.roll_deg) * kRadPerDeg / (2 * h),
                   thetad = (a1.pitch_deg - a0.pitch_deg) * kRadPerDeg / (2 * h);
      const double psid = tr.yaw_rate_rad_s(t);
      // Body rates from Euler-angle rates (inverse of the kinematics in track/gyro_ekf.hpp).
      const cv::Vec3d w(phid - psid * std::sin(theta), thetad * std::cos(phi) + psid * std::sin(phi) * std::cos(theta),
                        -thetad * std::sin(phi) + psid * std::cos(phi) * std::cos(theta));
      const cv::Vec3d m = w + o.gyro_bias_deg_s * kRadPerDeg + cv::Vec3d(noise(rng), noise(rng), noise(rng));
      imu->push_back({t, m});
    }
    // Advance one IMU step (midpoint yaw rate).
    const double psid = tr.yaw_rate_rad_s(t + 0.5 * dt);
    yaw += psid * dt;
    n += o.speed_m_s * dt * std::cos(yaw);
    e += o.speed_m_s * dt * std::sin(yaw);
    t += dt;
  }
  return rows;
}

std::vector<SimTruth> simulate_flight(const std::string& out_dir, const FlightOptions& fo, const SimOptions& so) {
  so.validate();
  const CameraModel cam = sensor_camera(so);  // throws before anything is written
  const fs::path root(out_dir);
  fs::create_directories(root / "images");
  fs::create_directories(root / "masks" / "sky");
  const Bars bars = so.letterbox ? letterbox_bars(so.size, so.seed) : Bars{};
  (so.letterbox ? padded_camera(cam, bars) : cam).write_camera_info((root / "camera.yaml").string());
  std::vector<cv::Point2d> ne;
  std::vector<FlightImu> imu;
  auto rows = flight_trajectory(fo, &ne, &imu);
  std::ofstream labels(root / "label.csv");
  if (!labels) throw Error(out_dir + ": cannot write label.csv");
  labels.precision(12);
  labels << "filename,has_horizon,slope,offset\n";
  SceneParams sc = so.scene;
  // Vibration: independent from frame to frame, so one stream drawn in frame order. (Seeding a
  // generator per frame from the frame's index makes its first draws a lattice in the index, a
  // slow pattern rather than a vibration.)
  cv::RNG jitter_rng(so.scene.seed * 31 + 1);
  for (size_t i = 0; i < rows.size(); ++i) {
    SimTruth& t = rows[i];
    sc.seed = so.scene.seed * 1000003ull + uint64_t(i);  // noise per frame; the world is fixed below
    SceneParams world = sc;  // one world (textures, clouds) for the whole flight, noise added per frame
    world.seed = so.scene.seed;
    world.noise_sigma = 0;
    CameraModel shaken = cam;
    if (fo.camera_jitter_deg > 0) {
      const double s = deg_to_rad(fo.camera_jitter_deg);
      const double ax = jitter_rng.gaussian(s), ay = jitter_rng.gaussian(s), az = jitter_rng.gaussian(s);
      shaken.R_body_cam = rot_x(ax) * rot_y(ay) * rot_z(az) * cam.R_body_cam;
    }
    RenderedFrame fr = render_forward(shaken, t.attitude, t.yaw_deg, ne[i], world);
    if (sc.noise_sigma > 0) {  // fresh sensor noise per frame on the same world
      cv::Mat noise(fr.bgr.size(), CV_16SC3);
      cv::RNG rng(sc.seed * 7919 + 17);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, sc.noise_sigma);
      cv::Mat f16;
      fr.bgr.convertTo(f16, CV_16SC3);
      f16 += noise;
      f16.convertTo(fr.bgr, CV_8UC3);
    }
    const OsdReadout live{t.t_s, fo.altitude_m, fo.speed_m_s};
    record_frame(fr, so, bars, so.scene.seed, &live);  // one OSD layout for the whole flight
    write_frame(root, int(i), fr, t, labels, so.jpeg_quality);
  }
  write_truth_csv((root / "truth.csv").string(), rows);
  std::ofstream f(root / "imu.csv");
  f.precision(10);
  f << "t_s,gx_rad_s,gy_rad_s,gz_rad_s,altitude_m\n";
  for (const auto& s : imu)
    f << s.t_s << ',' << s.rate_rad_s[0] << ',' << s.rate_rad_s[1] << ',' << s.rate_rad_s[2] << ',' << fo.altitude_m
      << '\n';
  return rows;
}

}  // namespace horizon
