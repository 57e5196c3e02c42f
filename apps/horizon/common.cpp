#include "common.hpp"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>

namespace horizon::cli {

namespace {
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) {
  g_stop_signal = sig;
  std::signal(sig, SIG_DFL);  // a second one is not caught
}
}  // namespace

void stop_on_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}
bool stop_requested() { return g_stop_signal != 0; }
int stop_signal() { return g_stop_signal; }

void add_common_options(CLI::App* app, CommonArgs& a) {
  add_enum_option(app, "--method", a.method, {Method::kGhld, Method::kHsv}, method_name, "Detection method");
  add_enum_option(app, "--preset", a.preset, {Preset::kDefault, Preset::kPaper}, preset_name,
                  "Parameter set: default (tuned) or paper (as published)");
  app->add_option("--camera", a.camera_file, "ROS camera_info or Kalibr camchain YAML");
  add_enum_option(app, "--imu-frame", a.imu_frame, {ImuFrame::kAuto, ImuFrame::kFrd, ImuFrame::kFlu}, imu_frame_name,
                  "Axes of a Kalibr camchain's IMU (T_cam_imu): frd, flu (ROS), or auto (told from the mounting)");
  app->add_option("--hfov", a.hfov_deg, "Horizontal field of view in degrees when no --camera is given")
      ->capture_default_str();
  add_enum_option(app, "--attitude-model", a.attitude_model, {AttitudeModel::kPinhole, AttitudeModel::kPaper},
                  attitude_model_name, "pinhole (exact) or paper (eqs. 4-6)");
  app->add_option(
      "--process-max-side", a.process_max_side,
      "Downscale frames whose longer side exceeds this before detection (0 = preset, -1 = full resolution)");
  app->add_flag("--dehaze", a.dehaze,
                "Run the Retinex + dark-channel dehazing front end before the method on every frame "
                "(ghld default: only hazy frames take a dehazed pass, by itself)");
  app->add_option("--min-confidence", a.min_confidence,
                  "Report a horizon only when its confidence reaches this (0-1); weaker lines are candidates. "
                  "Default: the preset's (0.3 for ghld default; 0 for the paper preset, hsv and --dehaze)");
  app->add_option_function<std::string>(
         "--sky-polarity",
         [&a](const std::string& v) {
           for (SkyPolarity p : {SkyPolarity::kAuto, SkyPolarity::kBright, SkyPolarity::kDark})
             if (v == sky_polarity_name(p)) a.sky_polarity = p;
         },
         "Which side of the horizon is the sky: auto (per frame), bright (visible light) or dark (thermal). "
         "Default: auto for ghld default; bright for the paper preset and hsv")
      ->check(CLI::IsMember({"auto", "bright", "dark"}));
  add_enum_option(app, "--spectral-band", a.band,
                  {SpectralBand::kUnknown, SpectralBand::kVisible, SpectralBand::kThermal}, spectral_band_name,
                  "What the camera sees, which tells the sky's side where --sky-polarity is auto: thermal (the "
                  "sky is the cold, darker side), visible (the brighter side) or unknown (told per frame). "
                  "Default: the camera file's spectral_band, else thermal for single-channel 16-bit frames "
                  "(a radiometric core's counts), else unknown");
  app->add_option_function<double>(
      "--altitude", [&a](double m) { a.altitude_m = m; },
      "Camera height above the sea or ground at the horizon, m: the attitude corrects the horizon's dip");
  app->add_option("--refraction", a.refraction_k, "Refraction coefficient k of the dip correction")
      ->capture_default_str();
  app->add_flag("--no-rectify", a.no_rectify,
                "With lens distortion, detect on the raw frame (not on the frame remapped to a pinhole)");
  app->add_flag("--quiet,-q", a.quiet, "No progress on stderr");
}

void add_kalman_options(CLI::App* app, KalmanParams& k, const std::string& what) {
  const std::string from = what.empty() ? "" : " (" + what + ")";
  add_enum_option(app, "--noise", k.noise, {NoiseModel::kAdaptive, NoiseModel::kFixed}, noise_model_name,
                  "Kalman noise: adaptive (learned from the measurements; the figures below are its start) or "
                  "fixed (the figures below)");
  app->add_option("--noise-window", k.noise_window_s, "Adaptive noise: memory of the estimate, s")
      ->capture_default_str();
  app->add_option("--meas-sigma-roll", k.roll_meas_sigma_deg, "Kalman measurement noise of roll, deg" + from)
      ->capture_default_str();
  app->add_option("--meas-sigma-pitch", k.pitch_meas_sigma_deg, "Kalman measurement noise of pitch, deg" + from)
      ->capture_default_str();
  app->add_option("--jerk-psd-roll", k.roll_jerk_psd, "Kalman process noise of roll, deg²/s⁵" + from)
      ->capture_default_str();
  app->add_option("--jerk-psd-pitch", k.pitch_jerk_psd, "Kalman process noise of pitch, deg²/s⁵" + from)
      ->capture_default_str();
  app->add_option("--init-accel-sigma-roll", k.roll_init_accel_sigma_deg_s2,
                  "Kalman prior σ of the initial roll acceleration, deg/s²" + from)
      ->capture_default_str();
  app->add_option("--init-accel-sigma-pitch", k.pitch_init_accel_sigma_deg_s2,
                  "Kalman prior σ of the initial pitch acceleration, deg/s²" + from)
      ->capture_default_str();
}

PipelineOptions make_pipeline_options(const CommonArgs& a) {
  PipelineOptions o;
  o.detector.method = a.method;
  o.detector.preset = a.preset;
  o.detector.process_max_side = a.process_max_side;
  o.detector.dehaze = a.dehaze;
  o.detector.min_confidence = a.min_confidence;
  o.detector.sky_polarity = a.sky_polarity;
  o.detector.band = a.band;
  o.altitude_m = a.altitude_m;
  o.refraction_k = a.refraction_k;
  o.rectify = !a.no_rectify;
  o.hfov_deg = a.hfov_deg;
  o.attitude_model = a.attitude_model;
  if (!a.camera_file.empty()) {
    o.camera = CameraModel::from_yaml(a.camera_file, a.imu_frame);
    o.camera->validate(a.camera_file);
  }
  if (!std::isfinite(a.hfov_deg) || a.hfov_deg <= 0 || a.hfov_deg >= 180)
    throw Error("--hfov " + std::to_string(a.hfov_deg) + ": expected a field of view in (0, 180) degrees");
  if (a.min_confidence != kPresetMinConfidence && !(a.min_confidence >= 0 && a.min_confidence <= 1))
    throw Error("--min-confidence " + std::to_string(a.min_confidence) + ": expected a value in [0, 1]");
  o.validate();
  return o;
}

Progress::Progress(bool quiet, std::string label) : enabled_(!quiet && isatty(2)), label_(std::move(label)) {}

void Progress::update(int done, int total) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const int64_t all = total > 0 ? total : total_;
  if (shown_ && now - last_ < std::chrono::milliseconds(100) && done != all) return;
  last_ = now;
  shown_ = true;
  const double s = std::chrono::duration<double>(now - start_).count();
  const double rate = s > 0 ? done / s : 0.0;
  if (all <= 0) {
    std::fprintf(stderr, "\r%s %d frames, %.1f frames/s", label_.c_str(), done, rate);
    return;
  }
  const double f = std::clamp(double(done) / double(all), 0.0, 1.0);
  char bar[31];
  const int filled = int(f * 30);
  for (int i = 0; i < 30; ++i) bar[i] = i < filled ? '#' : '.';
  bar[30] = '\0';
  const int eta = rate > 0 ? int(double(all - done) / rate) : 0;
  std::fprintf(stderr, "\r%s [%s] %d/%lld %3.0f %% %.1f frames/s ETA %d:%02d ", label_.c_str(), bar, done,
               (long long)all, 100 * f, rate, eta / 60, eta % 60);
}

void Progress::finish() {
  if (enabled_ && shown_) std::fprintf(stderr, "\n");
  shown_ = false;
}

}  // namespace horizon::cli
