// horizon simulate OUT : rendered frames with exact truth, in the dataset layout `eval` reads.
#include "commands.hpp"
#include "common.hpp"

#include "horizon/polar.hpp"
#include "horizon/sim.hpp"

#include <cstdio>

namespace horizon::cli {

namespace {
struct SimArgs {
  std::string out;
  SimOptions o;
  bool flight = false;
  bool sky = false, mosaic = false, sun_in_view = false, multiple_scattering = false;
  CLI::Option* clouds_option = nullptr;  // --clouds; given or not
  std::vector<double> sun_elevation{10, 70};
  bool thin_sky = false, no_horizon = false;
  double max_tilt = 30, dop_noise = 0.02;
  FlightOptions f;
  std::vector<double> gaps;  // start times of no-horizon stretches
  std::vector<double> turbulence_band{0.7, 3.0};
  double gap_s = 2.0, gap_pitch = 60.0;
  int width = 480, height = 300;
  uint64_t seed = 1;
  bool altitude_given = false;
};

// A skyline rises above the horizon only from low down: without --altitude, 2 m (a ground
// vehicle, a low FPV pass).
constexpr double kSkylineAltitudeM = 2.0;

int run_simulate(SimArgs a) {
  if (a.thin_sky && a.no_horizon) throw Error("simulate: --thin-sky and --no-horizon exclude each other");
  a.o.views = a.thin_sky ? Views::kThinSky : (a.no_horizon ? Views::kNoHorizon : Views::kRandom);
  a.o.size = {a.width, a.height};
  a.o.seed = a.seed;
  a.o.scene.seed = a.seed;
  if (a.o.scene.skyline != Skyline::kNone && !a.altitude_given) a.o.scene.altitude_m = kSkylineAltitudeM;
  if (a.sky) {
    SkySimOptions so;
    so.rows = a.o.frames;
    so.seed = a.seed;
    so.max_tilt_deg = a.max_tilt;
    so.mosaic = a.mosaic;
    so.sky.dop_noise = a.dop_noise;
    so.sky.cloud_cover = a.clouds_option && a.clouds_option->count() > 0 ? a.o.scene.cloud_cover : 0.0;
    so.sky.multiple_scattering = a.multiple_scattering;
    so.sun_in_view = a.sun_in_view;
    so.min_sun_elevation_deg = a.sun_elevation[0];
    so.max_sun_elevation_deg = a.sun_elevation[1];
    if (a.width != 480 || a.height != 300) so.size = {a.width, a.height};
    simulate_sky_batch(a.out, so);
    std::printf(
        "horizon simulate --sky: %d rows in %s: batch.csv (the input of horizon heading --batch), truth.csv, "
        "camera.yaml, images/\n",
        so.rows, a.out.c_str());
    return 0;
  }
  if (a.flight) {
    a.o.scene.sun_in_view = a.sun_in_view;
    a.f.frames = a.o.frames;
    a.f.fps = a.o.fps;
    a.f.seed = a.seed;
    a.f.altitude_m = a.o.scene.altitude_m;
    for (double g : a.gaps) a.f.gaps.push_back({g, a.gap_s, a.gap_pitch});
    a.f.turbulence_band_hz[0] = a.turbulence_band[0];
    a.f.turbulence_band_hz[1] = a.turbulence_band[1];
    const auto rows = simulate_flight(a.out, a.f, a.o);
    int with = 0;
    for (auto& r : rows) with += r.has_horizon;
    std::printf(
        "horizon simulate --flight: %zu frames at %.0f fps (%d with a horizon) in %s: images/, masks/sky/, "
        "label.csv, truth.csv, imu.csv, camera.yaml\n",
        rows.size(), a.o.fps, with, a.out.c_str());
    return 0;
  }
  a.o.scene.sun_in_view = a.sun_in_view;
  const auto rows = simulate_dataset(a.out, a.o);
  int with = 0;
  for (auto& r : rows) with += r.has_horizon;
  std::printf(
      "horizon simulate: %zu frames (%d with a horizon) in %s: images/, masks/sky/, label.csv, truth.csv, "
      "camera.yaml\n",
      rows.size(), with, a.out.c_str());
  return 0;
}
// The options of `simulate --sky`.
void add_sky_options(CLI::App* c, const std::shared_ptr<SimArgs>& a) {
  c->add_flag("--sky", a->sky,
              "Polarizer images of a Rayleigh sky for horizon heading (size 320x256 unless --width/--height)");
  c->add_flag("--mosaic", a->mosaic, "With --sky: write IMX250MZR mosaics instead of four images");
  c->add_option("--max-tilt", a->max_tilt, "With --sky: roll and pitch uniform in ±this, degrees")
      ->capture_default_str();
  c->add_option("--dop-noise", a->dop_noise, "With --sky: DoP noise")->capture_default_str();
  c->add_flag("--sun-in-view", a->sun_in_view,
              "Put the sun in the frame, with its saturated disc and its glare (forward camera: low over the "
              "horizon, with lens-flare ghosts)");
  c->add_flag("--multiple-scattering", a->multiple_scattering,
              "With --sky: DoP lowered toward the horizon and neutral points near the sun and the antisun");
  c->add_option("--sun-elevation", a->sun_elevation, "With --sky: the sun's elevation range LO,HI, degrees")
      ->delimiter(',')
      ->expected(2)
      ->check(CLI::Range(0.5, 90.0))
      ->capture_default_str();
}

}  // namespace

Runner add_simulate(CLI::App& app) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* c = app.add_subcommand("simulate", "Render a synthetic forward camera with exact truth");
  c->add_option("out", a->out, "Output folder")->required();
  c->add_option("--frames,-n", a->o.frames, "Number of frames")->capture_default_str();
  c->add_option("--seed", a->seed, "Random seed (attitudes, textures, noise)")->capture_default_str();
  c->add_option("--width", a->width, "Image width")->capture_default_str();
  c->add_option("--height", a->height, "Image height")->capture_default_str();
  c->add_option("--hfov", a->o.hfov_deg, "Horizontal field of view, degrees")->capture_default_str();
  c->add_option("--max-roll", a->o.max_roll_deg, "Roll uniform in ±this, degrees")->capture_default_str();
  c->add_option("--max-pitch", a->o.max_pitch_deg, "Pitch uniform in ±this, degrees")->capture_default_str();
  c->add_option("--altitude", a->o.scene.altitude_m, "Altitude above the ground, m (2 with --skyline)")
      ->capture_default_str()
      ->each([a](const std::string&) { a->altitude_given = true; });
  c->add_option("--visibility", a->o.scene.visibility_m, "Visibility (haze), m; 0 = none")->capture_default_str();
  a->clouds_option =
      c->add_option(
           "--clouds", a->o.scene.cloud_cover,
           "Cloud cover in [0, 1] (with --sky: the share of the image under unpolarized clouds, 0 unless given)")
          ->check(CLI::Range(0.0, 1.0))
          ->capture_default_str();
  c->add_option("--noise", a->o.scene.noise_sigma, "Sensor noise sigma, grey levels")->capture_default_str();
  c->add_option("--brightness", a->o.scene.brightness, "Exposure factor (< 1 = low light)")->capture_default_str();
  c->add_flag("--overcast", a->o.scene.overcast,
              "Grey sky without blue (thermal: a stratus deck, warmer and more even than a clear sky)");
  c->add_flag("--dusk", a->o.scene.dusk, "Dusk: an orange-to-blue sky over a ground in twilight");
  c->add_flag("--thin-sky", a->thin_sky, "Attitudes that leave 2-10 % of the frame as sky");
  c->add_flag("--no-horizon", a->no_horizon, "Views without a horizon: ground-only and sky-only, alternately");
  c->add_flag("--letterbox", a->o.letterbox, "Pad the frames to 16:9 with constant bars (DVR, 4:3 in 16:9)");
  c->add_flag("--osd", a->o.osd,
              "Draw an FPV on-screen display (text, crosshair, gauges) over each frame: a layout per frame, "
              "or with --flight one layout whose readouts follow the flight");
  add_enum_option(c, "--skyline", a->o.scene.skyline, {Skyline::kTrees, Skyline::kBuildings, Skyline::kHills},
                  skyline_name, "Clutter on the skyline: trees, buildings or hills (its top hides the horizon)");
  add_enum_option(c, "--lens", a->o.lens, {Lens::kPinhole, Lens::kWide, Lens::kFisheye}, lens_name,
                  "pinhole, wide (plumb_bob k1 = -0.3, k2 = 0.1) or fisheye (equidistant over --hfov)");
  c->add_flag("--thermal", a->o.scene.thermal,
              "A thermal (LWIR) camera: cold sky over warm land or sea, 16-bit radiometric PNG frames");
  add_enum_option(c, "--surface", a->o.scene.surface, {Surface::kLand, Surface::kSea}, surface_name,
                  "What lies under the horizon: land or sea");
  c->add_flag_function(
      "--flat-earth", [a](int64_t) { a->o.scene.earth_radius_m = 0; },
      "An infinite flat ground instead of the spherical Earth (no dip of the horizon)");
  c->add_option("--refraction", a->o.scene.refraction_k, "Atmospheric refraction coefficient k (0 = none)")
      ->capture_default_str();
  c->add_option("--motion-blur", a->o.scene.motion_blur_px, "Linear motion blur over the exposure, pixels")
      ->capture_default_str();
  c->add_option("--jpeg-quality", a->o.jpeg_quality, "Write the frames as JPEG of this quality (0 = PNG)")
      ->capture_default_str();
  add_sky_options(c, a);
  c->add_flag("--flight", a->flight,
              "A continuous flight (smooth manoeuvres, turbulence, gyro log) instead of random attitudes");
  c->add_option("--fps", a->o.fps, "Frame rate of the flight")->capture_default_str()->check(CLI::Range(0.1, 10000.0));
  c->add_option("--turbulence", a->f.turbulence_deg, "Turbulence RMS per angle, degrees")->capture_default_str();
  c->add_option("--turbulence-band", a->turbulence_band, "Turbulence frequency band LO,HI in Hz")
      ->delimiter(',')
      ->expected(2)
      ->capture_default_str();
  c->add_option("--roll-amplitude", a->f.roll_amplitude_deg, "Manoeuvre roll amplitude, degrees")
      ->capture_default_str();
  c->add_option("--pitch-amplitude", a->f.pitch_amplitude_deg, "Manoeuvre pitch amplitude, degrees")
      ->capture_default_str();
  c->add_option("--gap", a->gaps, "Start time (s) of a stretch without horizon (a pull-up); repeatable");
  c->add_option("--gap-duration", a->gap_s, "Duration of each stretch, s")->capture_default_str();
  c->add_option("--gap-pitch", a->gap_pitch, "Pitch added during a stretch, degrees (negative: a dive)")
      ->capture_default_str();
  c->add_option("--camera-jitter", a->f.camera_jitter_deg,
                "Camera vibration sigma per axis per frame, degrees (flight)")
      ->capture_default_str();
  c->add_option("--imu-rate", a->f.imu_rate_hz, "Gyro log rate, Hz")->capture_default_str();
  c->add_option("--gyro-noise", a->f.gyro_noise_deg_s, "Gyro noise sigma, deg/s")->capture_default_str();
  return [a] { return run_simulate(*a); };
}

}  // namespace horizon::cli
