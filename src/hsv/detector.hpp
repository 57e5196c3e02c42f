// The second paper's detector (seed 001, Section 2): HSV dynamic-threshold sky mask →
// adaptive bilateral Canny on the mask → PPHT → the horizon among the segments. The dehazing
// front end (dehaze.hpp) is separate and serves any method (see make_detector).
#pragma once

#include "horizon/detector.hpp"
#include "hsv/dehaze.hpp"
#include "hsv/edges.hpp"
#include "hsv/segment.hpp"
#include "refine/edge_refine.hpp"

namespace horizon::hsv {

struct HsvParams {
  HsvSegmentParams segment;
  CannyParams canny;
  HoughParams hough;
  refine::EdgeRefineParams edges;  // beyond the paper (refine/edge_refine.hpp)
  int process_max_side = 480;      // frames larger are downscaled first
  double min_sky_fraction = 0.03;  // a smaller HSV sky mask means "no blue sky": abstain

  static HsvParams paper();  // 2.2–2.3 as published, the line straight from PPHT
  static HsvParams tuned();  // + the line placed on the frame's edges at input resolution
  void validate() const;
};

class HsvDetector final : public Detector {
 public:
  explicit HsvDetector(HsvParams params);
  using Detector::detect;
  Detection detect(const cv::Mat& bgr8, const Line* prior) override;
  std::string name() const override { return "hsv"; }

 private:
  HsvParams params_;
  HsvWorkspace ws_;
  cv::Mat small_, gray_;
  std::vector<cv::Point2d> boundary_in_;
};

// Any detector behind the Retinex + dark-channel front end.
class DehazedDetector final : public Detector {
 public:
  DehazedDetector(std::unique_ptr<Detector> inner, DehazeParams params);
  using Detector::detect;
  Detection detect(const cv::Mat& bgr8, const Line* prior) override;
  std::string name() const override { return inner_->name() + "+dehaze"; }

 private:
  std::unique_ptr<Detector> inner_;
  DehazeParams params_;
  DehazeWorkspace ws_;
};

}  // namespace horizon::hsv
