#include "horizon/hsv.hpp"

#include "hsv/edges.hpp"
#include "hsv/segment.hpp"
#include "image/dehaze.hpp"
#include "refine/edge_refine.hpp"

#include "geometry/line_fit.hpp"
#include "image/processing.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace horizon::hsv {

HsvParams HsvParams::paper() { return HsvParams{}; }

HsvParams HsvParams::tuned() {
  HsvParams p;
  p.edges.enabled = true;
  p.segment.grow_pale = true;  // beyond the paper: segment.hpp
  p.process_max_side = 240;    // coarse mask, fine line: as for GHLD
  return p;
}

void HsvParams::validate() const {
  segment.validate();
  canny.validate();
  hough.validate();
  edges.validate();
  if (!(min_sky_fraction >= 0 && min_sky_fraction < 1)) throw Error("HSV: min_sky_fraction must be in [0, 1)");
}

namespace {

// The boundary of the mask's largest region, holes and border points dropped (processing px).
std::vector<cv::Point2d> largest_region_boundary(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  size_t biggest = 0;
  double area = -1;
  for (size_t i = 0; i < contours.size(); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > area) {
      area = a;
      biggest = i;
    }
  }
  std::vector<cv::Point2d> boundary;
  if (!contours.empty())
    for (auto& q : contours[biggest])
      if (q.x > 0 && q.y > 0 && q.x < mask.cols - 1 && q.y < mask.rows - 1) boundary.emplace_back(q.x, q.y);
  return boundary;
}

void no_horizon(Detection& det, Reason code, std::string why) {
  det.reason_code = code;
  det.reason = std::move(why);
}

}  // namespace

struct HsvDetector::Impl {
  HsvParams params;
  HsvWorkspace ws;
  cv::Mat small, gray;
  std::vector<cv::Point2d> boundary_in;

  void detect(const cv::Mat& bgr8, const Line* prior, Detection& det);
  bool sky_mask(const cv::Mat& work, const ProcessingScale& scale, Detection& det, double& frac);
  double place_line(const cv::Mat& bgr8, const ProcessingScale& scale, const Line& line_p,
                    const std::vector<cv::Point2d>& boundary, Detection& det);
};

HsvDetector::HsvDetector(HsvParams p) : impl_(std::make_unique<Impl>()) {
  p.validate();
  impl_->params = std::move(p);
}
HsvDetector::~HsvDetector() = default;

void HsvDetector::detect_line(const cv::Mat& bgr8, const Line* prior, Detection& out) {
  out = Detection{};
  impl_->detect(bgr8, prior, out);
}

// 2.2: the sky mask, and whether it leaves a horizon to look for (frac: its share of the frame).
bool HsvDetector::Impl::sky_mask(const cv::Mat& work, const ProcessingScale& scale, Detection& det, double& frac) {
  const cv::Mat& mask = segment_hsv(work, params.segment, ws);
  det.sky_mask = mask.clone();
  det.mask_scale = scale.sx;
  frac = double(cv::countNonZero(mask)) / double(mask.total());
  if (frac < params.min_sky_fraction) {
    no_horizon(det, Reason::kNoBlueSky,
               "no blue sky (the HSV sky mask covers " + std::to_string(int(std::lround(100 * frac))) +
                   " % of the frame; the hsv method needs a blue sky)");
    return false;
  }
  if (frac > 0.995) {
    no_horizon(det, Reason::kAllSky, "the HSV sky mask covers the whole frame");
    return false;
  }
  return true;
}

// The line in input pixels, on the frame's own edges when the refinement is on; returns the
// sharpness factor of the confidence.
double HsvDetector::Impl::place_line(const cv::Mat& bgr8, const ProcessingScale& scale, const Line& line_p,
                                     const std::vector<cv::Point2d>& boundary, Detection& det) {
  det.line = scale.line_to_input(line_p);
  double sharpness = 1.0;
  if (params.edges.enabled) {
    cv::cvtColor(bgr8, gray, cv::COLOR_BGR2GRAY);
    boundary_in.clear();
    const double band = 0.05 * std::max(det.sky_mask.cols, det.sky_mask.rows);
    for (auto& q : boundary)
      if (std::fabs(line_p.signed_distance(q)) < band) boundary_in.push_back(scale.to_input(q));
    const auto er = refine::refine_on_edges(gray, det.line, boundary_in, params.edges);
    if (er.found) {
      det.line = er.line;
      det.boundary_px = er.points;
    }
    sharpness = refine::sharpness_factor(er, params.edges, bgr8.size());
  }
  if (det.boundary_px.empty())
    for (auto& q : boundary)
      if (std::fabs(line_p.signed_distance(q)) < 2.0) det.boundary_px.push_back(scale.to_input(q));
  return sharpness;
}

void HsvDetector::Impl::detect(const cv::Mat& bgr8, const Line* prior, Detection& det) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3) throw Error("HSV: expected an 8-bit 3-channel image");
  const std::string too_small = too_small_reason(bgr8.size());
  if (!too_small.empty()) return no_horizon(det, Reason::kImageTooSmall, too_small);
  const cv::Mat& work = to_processing_size(bgr8, params.process_max_side, small);
  const ProcessingScale scale(bgr8.size(), work.size());
  double frac = 0;
  if (!sky_mask(work, scale, det, frac)) return;
  const cv::Mat& mask = det.sky_mask;
  // 2.3: adaptive bilateral Canny on the mask, PPHT, the horizon among the segments.
  const CannyResult edges = adaptive_bilateral_canny(mask, params.canny);
  const HoughPick pick = pick_horizon_segments(edges.edges, mask, params.hough);
  if (!pick.found) return no_horizon(det, Reason::kNoStraightEdge, "no straight edge along the HSV sky mask");
  const Line line_p = orient_toward_mask(pick.line, mask);
  const std::vector<cv::Point2d> boundary = largest_region_boundary(mask);
  const double support = boundary_support(line_p, boundary);

  det.has_horizon = true;
  for (int i : pick.chosen) {
    const cv::Vec4i& s = pick.segments[size_t(i)];
    det.segments_px.push_back(scale.segment_to_input(cv::Vec4f(float(s[0]), float(s[1]), float(s[2]), float(s[3]))));
  }
  const double sharpness = place_line(bgr8, scale, line_p, boundary, det);
  // Confidence: the chosen segments' agreement with the mask × the share of the mask's boundary
  // the line explains (a patchy mask, blue holes in clouds, explains little) × the edge's
  // sharpness (refine/edge_refine.hpp).
  det.confidence = std::clamp(pick.agreement * support * sharpness, 0.0, 1.0);
  if (prior && prior->valid() && !agrees_with_prior(det.line, *prior, bgr8.size())) det.confidence *= 0.5;
  det.sky_score = frac;
  cv::Moments m = cv::moments(mask, true);
  if (m.m00 > 0) det.sky_centroid_px = scale.to_input({m.m10 / m.m00, m.m01 / m.m00});
}

struct DehazedDetector::Workspace {
  DehazeWorkspace dehaze;
};

DehazedDetector::DehazedDetector(std::unique_ptr<Detector> inner, DehazeParams p)
    : inner_(std::move(inner)), params_(std::move(p)), ws_(std::make_unique<Workspace>()) {
  params_.validate();
  set_min_confidence(inner_->min_confidence());  // applied once, here
  inner_->set_min_confidence(0.0);
}
DehazedDetector::~DehazedDetector() = default;

void DehazedDetector::detect_line(const cv::Mat& bgr8, const Line* prior, Detection& out) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3) throw Error("dehaze: expected an 8-bit 3-channel image");
  if (!too_small_reason(bgr8.size()).empty()) return inner_->detect_into(bgr8, prior, out);
  inner_->detect_into(dehaze(bgr8, params_, ws_->dehaze), prior, out);
}

}  // namespace horizon::hsv
