// The GHLD detector (seed 000, Section III): segmentation → cascade filtering → line extraction.
// It composes the stage functions; each stage keeps its own Params.
#pragma once

#include "ghld/cascade.hpp"
#include "ghld/line_extract.hpp"
#include "ghld/segment.hpp"
#include "ghld/sky_grow.hpp"
#include "horizon/detector.hpp"
#include "image/processing.hpp"
#include "refine/edge_refine.hpp"

namespace horizon::ghld {

struct GhldParams {
  SegmentParams segment;
  CascadeParams cascade;
  SkyGrowParams grow;  // beyond the paper (sky_grow.hpp)
  LineParams line;
  refine::EdgeRefineParams edges;  // beyond the paper (edge_refine.hpp)
  int process_max_side = 480;  // IV-A: frames were downsampled to 480×300 for real time

  // The parameters exactly as published (III-B, III-C, Algorithm 1).
  static GhldParams paper();
  // Our default: the paper's stages with the refinement beyond the paper switched on.
  static GhldParams tuned();
  void validate() const;
};

// 1 when the sky side is at most two thirds as textured as the ground side, falling to 0 when they are
// alike (mean absolute neighbour difference of the grey image inside vs. outside the mask).
double smoothness_factor(const cv::Mat& gray8, const cv::Mat& sky_mask);

class GhldDetector final : public Detector {
 public:
  explicit GhldDetector(GhldParams params);
  using Detector::detect;
  Detection detect(const cv::Mat& bgr8, const Line* prior) override;
  void detect_into(const cv::Mat& bgr8, const Line* prior, Detection& out) override;
  std::string name() const override { return "ghld"; }
  const GhldParams& params() const { return params_; }
  // Diagnostics of the last frame (segmentation and cascade), for tests and overlays.
  const Segmentation& last_segmentation() const { return seg_; }
  const CascadeResult& last_cascade() const { return cascade_; }

 private:
  GhldParams params_;
  // Every stage's buffers, kept across frames.
  SegmentWorkspace seg_ws_;
  CascadeWorkspace cascade_ws_;
  SkyGrowWorkspace grow_ws_;
  LineWorkspace line_ws_;
  refine::EdgeRefineWorkspace edge_ws_;
  Segmentation seg_;
  CascadeResult cascade_;
  LineResult line_;
  refine::EdgeRefineResult edge_;
  cv::Mat gray_, small_;
  DownscaleScratch resize_scratch_;
  std::vector<cv::Point2d> boundary_in_;
};

}  // namespace horizon::ghld
