#include "common.hpp"

#include <cstdio>
#include <unistd.h>

namespace horizon::cli {

void add_common_options(CLI::App* app, CommonArgs& a) {
  app->add_option("--method", a.method, "Detection method")->check(CLI::IsMember(detector_methods()))->capture_default_str();
  app->add_option("--preset", a.preset, "Parameter set: default (tuned) or paper (as published)")
      ->check(CLI::IsMember(detector_presets()))->capture_default_str();
  app->add_option("--camera", a.camera_file, "ROS camera_info or Kalibr camchain YAML");
  app->add_option("--hfov", a.hfov_deg, "Horizontal field of view in degrees when no --camera is given")->capture_default_str();
  app->add_option("--attitude-model", a.attitude_model, "pinhole (exact) or paper (eqs. 4-6)")
      ->check(CLI::IsMember({"pinhole", "paper"}))->capture_default_str();
  app->add_option("--process-max-side", a.process_max_side,
                  "Downscale frames whose longer side exceeds this before detection (0 = preset, -1 = full resolution)");
  app->add_flag("--dehaze", a.dehaze, "Run the Retinex + dark-channel dehazing front end before the method");
  app->add_flag("--quiet,-q", a.quiet, "No progress on stderr");
}

PipelineOptions make_pipeline_options(const CommonArgs& a) {
  PipelineOptions o;
  o.detector.method = a.method;
  o.detector.preset = a.preset;
  o.detector.process_max_side = a.process_max_side;
  o.detector.dehaze = a.dehaze;
  o.hfov_deg = a.hfov_deg;
  o.attitude_model = a.attitude_model;
  if (!a.camera_file.empty()) o.camera = CameraModel::from_yaml(a.camera_file);
  o.validate();
  return o;
}

Progress::Progress(bool quiet, std::string label) : enabled_(!quiet && isatty(2)), label_(std::move(label)) {}

void Progress::update(int done, int total) {
  if (!enabled_) return;
  if (total > 0) std::fprintf(stderr, "\r%s %d/%d", label_.c_str(), done, total);
  else std::fprintf(stderr, "\r%s %d", label_.c_str(), done);
  shown_ = true;
}

void Progress::finish() {
  if (enabled_ && shown_) std::fprintf(stderr, "\n");
  shown_ = false;
}

}  // namespace horizon::cli
