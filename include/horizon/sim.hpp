// A synthetic forward camera with exact truth: sky gradient, clouds, textured ground or sea at an
// altitude over a spherical Earth, aerial haze and sensor noise, in visible light or thermal
// infrared. Used by the tests, the demo and `horizon simulate`.
//
// The Earth is a sphere (SceneParams::earth_radius_m, refraction folded into its effective radius,
// attitude.hpp), so the visible horizon lies the dip below the horizontal: the truth line is
// dipped_line_from_attitude() (the flat plane, earth_radius_m = 0, gives line_from_attitude()).
// Aerial haze (Koschmieder, extinction β = 3.912 / visibility) fades the far ground into the
// horizon colour, so the visible sky-ground edge lies slightly below the true horizon; that offset
// is part of what is measured.
#pragma once

#include "horizon/attitude.hpp"
#include "horizon/camera.hpp"
#include "horizon/polar.hpp"
#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace horizon {

// Clutter on the skyline: a ring of it standing on the ground around the camera, at a horizontal
// distance, whose top at each azimuth is a height above the ground. It hides the sky (and the
// ground beyond it) wherever it rises above the line of sight, so the visible sky-ground
// boundary is the clutter's top, not the true horizon, when the camera is low.
enum class Skyline : uint8_t {
  kNone,
  kTrees,      // crowns 8–25 m high, ragged, with clearings; 300 m away
  kBuildings,  // flat-topped blocks 6–40 m high and 10–40 m wide, with gaps; 400 m away
  kHills,      // a smooth ridge 30–150 m high, 3 km away and hazy
};
const char* skyline_name(Skyline skyline);  // "none", "trees", "buildings", "hills"

// What lies under the horizon.
enum class Surface : uint8_t {
  kLand,  // fields and forest
  kSea,   // open water with waves: it mirrors the sky (Fresnel), most at grazing angles
};
const char* surface_name(Surface surface);  // "land", "sea"

struct SceneParams {
  double altitude_m = 50.0;       // camera height above the ground plane
  double visibility_m = 15000.0;  // meteorological visibility (haze); <= 0 for none
  double cloud_cover = 0.35;      // fraction of the sky with clouds, [0, 1]
  double noise_sigma = 2.0;       // sensor noise, grey levels (8-bit)
  double brightness = 1.0;        // global exposure factor (low light < 1)
  bool overcast = false;          // grey sky without blue; thermal: a stratus deck overhead
  bool dusk = false;              // the sun just set: an orange-to-blue sky over a ground in twilight
  int supersample = 2;            // rays per pixel side (anti-aliasing)
  Skyline skyline = Skyline::kNone;
  // A linear motion blur of this length in pixels over the exposure, its direction drawn from
  // the seed; the truth (mask, line) is the scene at mid-exposure. 0 = none.
  double motion_blur_px = 0;
  Surface surface = Surface::kLand;
  // The Earth's radius (0 = an infinite flat plane) and the refraction coefficient k of
  // horizon_dip_deg(): rays travel straight over a sphere of radius R / (1 − k).
  double earth_radius_m = kEarthRadiusM;
  double refraction_k = kStandardRefraction;
  // A thermal (LWIR, white-hot) camera instead of a visible one: the apparent temperature of the
  // scene (a clear sky cold at the zenith and near the air's temperature at the horizon, warm land
  // or sea, the sea's emissivity falling at grazing angles where it mirrors the sky, and the
  // air's own emission along the path), as 16-bit radiometric counts with noise and column
  // fixed-pattern noise. noise_sigma is then in counts (about 25 mK each).
  bool thermal = false;
  // The sun in the frame, low over the horizon (0.5–20° up, where the frame shows sky there), as
  // a camera sees it: its saturated disc, the glare the lens spreads around it over sky and ground
  // alike (a core falling off over a few degrees and a wide halo), and lens-flare ghosts, tinted
  // discs on the line from the sun through the image centre. Visible light only; drawn from the
  // seed, so the frame's truth is unchanged.
  bool sun_in_view = false;
  uint64_t seed = 1;  // texture, clouds and noise
  void validate() const;
};

struct RenderedFrame {
  cv::Mat bgr;       // CV_8UC3 (thermal: raw16 through to_bgr8's stretch)
  cv::Mat raw16;     // CV_16U radiometric counts of a thermal frame; empty for visible light
  cv::Mat sky_mask;  // CV_8U, 255 where the pixel's ray meets neither the Earth nor clutter
  Line horizon;      // visible horizon in ideal pixels (sky on the positive side); invalid if none
  // The visible horizon as the frame shows it (sky on the positive side): under a distorting lens
  // the chord of its curve in raw pixels, else `horizon`. Invalid if none.
  Line horizon_raw;
  bool has_horizon = false;  // the true horizon's image crosses the frame
};

// Render one frame. `yaw_deg` turns the ground texture and clouds; `north_east_m` moves the camera.
RenderedFrame render_forward(const CameraModel& camera, const Attitude& attitude, double yaw_deg,
                             cv::Point2d north_east_m, const SceneParams& scene);

struct SimTruth {
  int frame = 0;
  std::string filename;
  double t_s = 0;
  Attitude attitude;
  double yaw_deg = 0, altitude_m = 0;
  bool has_horizon = false;
  cv::Point2d p1, p2;  // true horizon at the image border
  Line horizon;        // RenderedFrame::horizon_raw: the line the frame shows
};

// The lens of a rendered set.
enum class Lens : uint8_t {
  kPinhole,  // no distortion; hfov_deg is the field of view
  kWide,     // plumb_bob with k1 = −0.3, k2 = 0.1 (strong barrel) on the pinhole of hfov_deg
  kFisheye,  // equidistant (cv::fisheye, k = 0) whose width spans hfov_deg
};
const char* lens_name(Lens lens);  // "pinhole", "wide", "fisheye"
// The camera a set is rendered with: size, field of view and lens. Throws horizon::Error for a
// camera CameraModel::validate refuses (a wide lens whose fixed distortion folds over at a large
// field of view), so that simulate_dataset and simulate_flight fail before writing anything.
CameraModel simulated_camera(cv::Size size, double hfov_deg, Lens lens);

// Which views a rendered set holds.
enum class Views : uint8_t {
  kRandom,     // roll and pitch uniform in ±max_roll_deg, ±max_pitch_deg
  kThinSky,    // roll as above, pitch such that 2–10 % of the frame is sky (nose down, low altitude)
  kNoHorizon,  // no horizon in the frame: ground-only and sky-only views, alternately
};

struct SimOptions {
  int frames = 20;
  uint64_t seed = 1;
  cv::Size size{480, 300};  // the sensor's image; letterbox pads it
  double hfov_deg = 73.3;
  Lens lens = Lens::kPinhole;
  double max_roll_deg = 60, max_pitch_deg = 18;  // random attitudes uniform in ±these
  double fps = 30;
  SceneParams scene;
  Views views = Views::kRandom;
  // A 16:9 recording of the sensor's image: constant bars (black or a uniform colour, their widths
  // drawn once per set from the seed) pad it, as a DVR or a 4:3 camera in a 16:9 stream does. The
  // truth, the masks and camera.yaml are those of the padded frame.
  bool letterbox = false;
  // An on-screen display drawn over every frame: text, a crosshair, gauges and a recording dot,
  // thin high-contrast glyphs as FPV OSDs draw them. simulate_dataset draws a layout, a font and
  // readouts per frame; simulate_flight draws one layout and font for the flight, as a real OSD
  // stays put over a video, and its readouts (the clock, altitude, speed, the battery) follow it.
  bool osd = false;
  int jpeg_quality = 0;  // > 0: frames written as JPEG of this quality (1–100); 0: PNG
  void validate() const;
};

// Random attitudes, one independent frame each (yaw and position random too).
// Writes images/, masks/sky/, label.csv (the dataset layout `horizon eval` reads), truth.csv
// and camera.yaml into out_dir. Returns the truth rows.
std::vector<SimTruth> simulate_dataset(const std::string& out_dir, const SimOptions& options);
void write_truth_csv(const std::string& path, const std::vector<SimTruth>& rows);

}  // namespace horizon

namespace horizon {
// Read a truth.csv written by write_truth_csv. Throws horizon::Error.
std::vector<SimTruth> read_truth_csv(const std::string& path);
}  // namespace horizon

namespace horizon {
// A smooth manoeuvring flight: roll and pitch as sums of slow sinusoids (random phases from the
// seed), yaw following the turn, constant altitude and speed. Frame times are i / fps.
// Turbulence: a sum of eight sinusoids with frequencies uniform in `turbulence_band_hz` per angle
// (random phases), scaled to an RMS of `turbulence_deg` — smooth, so the gyro log is its exact
// derivative. The default band, 0.7–3 Hz, is a harsh case; an airframe's roll and short-period
// modes filter gusts to roughly 0.2–1.2 Hz.
// Gaps: stretches with no horizon, where the aircraft pulls up (or dives) by `gap_pitch_deg` for
// `gap_s` seconds (raised-cosine ramps of `gap_ramp_s` on either side).
struct FlightGap {
  double start_s = 0, duration_s = 2.0, pitch_deg = 60.0;
};
struct FlightOptions {
  int frames = 90;
  double fps = 30;
  uint64_t seed = 1;
  double roll_amplitude_deg = 35, pitch_amplitude_deg = 8;
  double turbulence_deg = 0.0;
  double turbulence_band_hz[2] = {0.7, 3.0};
  std::vector<FlightGap> gaps;
  double gap_ramp_s = 0.6;
  // Camera vibration: per frame, the camera turns about its mount by a random rotation with this
  // σ per axis (deg), unseen by the gyro — the kind of frame-to-frame measurement noise the
  // temporal filters exist for (seed 000 reports raw error variances of 1.5–3.7 deg²).
  double camera_jitter_deg = 0.0;
  double speed_m_s = 20;  // IV-A: the paper's UAV flew at 20 m/s
  double altitude_m = 50;
  // The gyro log (body rates p, q, r with noise and a constant bias).
  double imu_rate_hz = 200;
  double gyro_noise_deg_s = 0.2;
  cv::Vec3d gyro_bias_deg_s{0.4, -0.3, 0.2};
  void validate() const;
};
struct FlightImu {
  double t_s;
  cv::Vec3d rate_rad_s;  // measured (noise and bias)
};
std::vector<SimTruth> flight_trajectory(const FlightOptions& options, std::vector<cv::Point2d>* north_east_m = nullptr,
                                        std::vector<FlightImu>* imu = nullptr);
// Render the flight: images/, masks/sky/, label.csv, truth.csv, imu.csv
// (t_s,gx_rad_s,gy_rad_s,gz_rad_s,altitude_m), camera.yaml. SimOptions' letterbox and osd apply
// as in simulate_dataset (its views, max_roll_deg and max_pitch_deg do not: the flight's own do).
std::vector<SimTruth> simulate_flight(const std::string& out_dir, const FlightOptions& flight,
                                      const SimOptions& options);

// A single-scattering Rayleigh sky seen by the sky camera: DoP = δmax·sin²γ/(1 + cos²γ), E-vector
// ⟂ the scattering plane, intensity ∝ the Rayleigh phase (1 + cos²γ) with a darkening toward the
// horizon, sensor noise σ such that the DoP noise is `dop_noise` (2 % by default).
//
// Real-sky effects, each off by default:
// - cloud_cover: that fraction of the image under clouds, from a smooth random field (soft edges):
//   brighter, and unpolarized in proportion to their opacity;
// - sun_disc: the sun's disc (0.27° radius), saturated, and its glare (unpolarized light falling
//   off with the angle from the sun, which dilutes the DoP and saturates the sensor near it);
// - multiple_scattering: the DoP lowered toward the horizon (by up to 40 %), and the neutral points
//   of Babinet, Brewster and Arago (on the solar meridian, 20° from the sun and the antisun), about
//   which the DoP falls to 0.
struct RayleighSkyParams {
  double dop_max = 0.7;
  double dop_noise = 0.02;
  double brightness = 150;  // grey level of the unpolarized part at the zenith
  double cloud_cover = 0;   // [0, 1]
  bool sun_disc = false;
  bool multiple_scattering = false;
  uint64_t seed = 1;
};
struct PolarizerImages {
  cv::Mat i0, i45, i90, i135;  // CV_8U
  cv::Mat mosaic;              // CV_8U, twice the size, IMX250MZR layout
};
PolarizerImages render_polarized_sky(const CameraModel& sky_camera, const SunPosition& sun, double heading_deg,
                                     const Attitude& attitude, const RayleighSkyParams& params = {});

// `horizon simulate --sky`: rows of rendered polarizer images with random time and place (sun
// elevation within [min_sun_elevation_deg, max_sun_elevation_deg] by ERFA), heading and tilt, and
// their truth. Writes batch.csv (the `horizon heading --batch` input), truth.csv
// (row,heading_deg,roll_deg,pitch_deg,sun_azimuth_deg,sun_elevation_deg) and the images.
struct SkySimOptions {
  int rows = 20;
  uint64_t seed = 1;
  cv::Size size{320, 256};  // polarizer image size (the mosaic is twice this)
  double hfov_deg = 90;
  double max_tilt_deg = 30;
  double min_sun_elevation_deg = 10, max_sun_elevation_deg = 70;
  bool mosaic = false;
  bool sun_in_view = false;  // headings and tilts that put the sun inside the frame (sky.sun_disc set)
  RayleighSkyParams sky;
};
void simulate_sky_batch(const std::string& out_dir, const SkySimOptions& options);

}  // namespace horizon
