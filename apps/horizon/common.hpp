// Options shared by the subcommands and the small helpers they all use.
#pragma once

#include "horizon/pipeline.hpp"
#include "horizon/tracker.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

namespace horizon::cli {

struct CommonArgs {
  Method method = Method::kGhld;
  Preset preset = Preset::kDefault;
  std::string camera_file;
  double hfov_deg = 73.3;
  AttitudeModel attitude_model = AttitudeModel::kPinhole;
  int process_max_side = 0;
  bool quiet = false;
  bool dehaze = false;
  double min_confidence = kPresetMinConfidence;
  std::optional<SkyPolarity> sky_polarity;     // unset: the preset's own
  SpectralBand band = SpectralBand::kUnknown;  // unknown: the camera file's
  std::optional<double> altitude_m;            // the dip correction's height; unset: none
  double refraction_k = kStandardRefraction;
  bool no_rectify = false;               // PipelineOptions::rectify = false
  ImuFrame imu_frame = ImuFrame::kAuto;  // a Kalibr camchain's IMU axes
};

// An option whose value is one of the library's names for an enum (method_name, filter_name, ...):
// CLI11 checks the string against the names, and the enum is set from it. The help lists the
// names; a wrong one is an error naming the option and the choices.
template <typename E>
CLI::Option* add_enum_option(CLI::App* app, const std::string& flag, E& target, std::initializer_list<E> values,
                             const char* (*name)(E), const std::string& help) {
  std::vector<std::string> names;
  for (E v : values) names.push_back(name(v));
  const std::vector<E> choices(values);
  auto set = [&target, names, choices](const std::string& s) {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == s) target = choices[i];
  };
  return app->add_option_function<std::string>(flag, set, help)->check(CLI::IsMember(names))->default_str(name(target));
}

// SIGINT and SIGTERM during a batch: the row being written is finished, the output flushed,
// and the command exits 130 or 143 (128 + the signal). A second signal ends the process at once.
void stop_on_signals();
bool stop_requested();
int stop_signal();  // the signal that asked to stop, 0 when none

void add_common_options(CLI::App* app, CommonArgs& args);
// The Kalman filter's noise options (--meas-sigma-*, --jerk-psd-*, --init-accel-sigma-*), shared
// by detect and compare; `what` says where the figures come from.
void add_kalman_options(CLI::App* app, KalmanParams& kalman, const std::string& what);
// Builds and validates the pipeline options (reads the camera file). Throws horizon::Error.
PipelineOptions make_pipeline_options(const CommonArgs& args);

// Progress on stderr, only when stderr is a terminal and --quiet is not given.
// A progress line on a terminal (stderr), redrawn at most 10 times a second: the frames done,
// and with a known total a bar, the percentage, the rate and the time left.
class Progress {
 public:
  Progress(bool quiet, std::string label);
  bool enabled() const { return enabled_; }
  void set_total(int64_t total) { total_ = total; }  // ≤ 0: unknown
  void update(int done, int total = 0);
  void finish();

 private:
  bool enabled_;
  std::string label_;
  bool shown_ = false;
  int64_t total_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_{};
};

}  // namespace horizon::cli
