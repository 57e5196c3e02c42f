// Horizon detectors: one frame in, one Detection out. A detector knows nothing of cameras or
// time; attitude comes from the shared geometry (attitude.hpp) and time from the tracker.
#pragma once

#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace horizon {

struct DetectorOptions {
  std::string method = "ghld";     // "ghld" (seed 000) or "hsv" (seed 001, Section 2)
  std::string preset = "default";  // "default": our tuned parameters; "paper": the paper's, as published
  // Frames whose longer side exceeds this are downscaled before detection (the paper works at
  // 480×300 and 240×150). 0 = the preset's own choice; < 0 = full resolution.
  int process_max_side = 0;
  bool dehaze = false;  // run the Retinex + dark-channel front end (seed 001, 2.1) first
  void validate() const;  // throws horizon::Error
};

class Detector {
 public:
  virtual ~Detector() = default;
  // `bgr8`: 8-bit, 3-channel (use to_bgr8 for anything else). Never throws for image content:
  // a frame without a usable horizon gives has_horizon = false and a reason.
  virtual Detection detect(const cv::Mat& bgr8) = 0;
  virtual std::string name() const = 0;
};

std::unique_ptr<Detector> make_detector(const DetectorOptions& options);
std::vector<std::string> detector_methods();
std::vector<std::string> detector_presets();

}  // namespace horizon
