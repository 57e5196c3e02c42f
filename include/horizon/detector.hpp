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
  virtual Detection detect(const cv::Mat& bgr8) { return detect(bgr8, nullptr); }
  // With a prior: the line the tracker predicts for this frame (input pixels, sky positive).
  // It supervises the choice of the line (GHLD: the cluster centre, III-E end) and a frame whose
  // line disagrees with it is scored down (confidence halved).
  virtual Detection detect(const cv::Mat& bgr8, const Line* prior) = 0;
  // The same into a caller's Detection, reusing its vectors and its sky_mask buffer (OpenCV's
  // output convention: a sky_mask header the caller kept is overwritten by the next frame).
  // GHLD then allocates nothing per frame at a steady frame size (bench/: allocs_per_frame); the
  // base version just assigns detect()'s result.
  virtual void detect_into(const cv::Mat& bgr8, const Line* prior, Detection& out) { out = detect(bgr8, prior); }
  virtual std::string name() const = 0;
};

std::unique_ptr<Detector> make_detector(const DetectorOptions& options);

// Whether a detected line agrees with a prior: angles within `max_angle_deg` and the lines within
// `max_offset_fraction` of the image height of each other at the image centre, sky on the same side.
bool agrees_with_prior(const Line& detected, const Line& prior, cv::Size image, double max_angle_deg = 10.0,
                       double max_offset_fraction = 0.1);
std::vector<std::string> detector_methods();
std::vector<std::string> detector_presets();

}  // namespace horizon
