#include "hsv/detector.hpp"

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
  p.process_max_side = 240;  // coarse mask, fine line: as for GHLD
  return p;
}

void HsvParams::validate() const {
  segment.validate();
  canny.validate();
  hough.validate();
  edges.validate();
  if (!(min_sky_fraction >= 0 && min_sky_fraction < 1)) throw Error("HSV: min_sky_fraction must be in [0, 1)");
}

HsvDetector::HsvDetector(HsvParams p) : params_(std::move(p)) { params_.validate(); }

Detection HsvDetector::detect(const cv::Mat& bgr8, const Line* prior) {
  Detection det;
  if (bgr8.empty() || bgr8.type() != CV_8UC3) throw Error("HSV: expected an 8-bit 3-channel image");
  det.reason = too_small_reason(bgr8.size());
  if (!det.reason.empty()) return det;
  const cv::Mat* work = &to_processing_size(bgr8, params_.process_max_side, small_);
  const double sx = double(bgr8.cols) / work->cols, sy = double(bgr8.rows) / work->rows;
  auto to_input = [&](cv::Point2d p) { return cv::Point2d(sx * p.x + 0.5 * (sx - 1), sy * p.y + 0.5 * (sy - 1)); };

  // 2.2: the sky mask.
  const cv::Mat& mask = segment_hsv(*work, params_.segment, ws_);
  det.sky_mask = mask.clone();
  det.mask_scale = sx;
  const double frac = double(cv::countNonZero(mask)) / double(mask.total());
  if (frac < params_.min_sky_fraction) {
    det.reason = "no blue sky (the HSV sky mask covers " + std::to_string(int(std::lround(100 * frac))) +
                 " % of the frame; the hsv method needs a blue sky)";
    return det;
  }
  if (frac > 0.995) {
    det.reason = "the HSV sky mask covers the whole frame";
    return det;
  }
  // 2.3: adaptive bilateral Canny on the mask, PPHT, the horizon among the segments.
  const CannyResult edges = adaptive_bilateral_canny(mask, params_.canny);
  const HoughPick pick = pick_horizon_segments(edges.edges, mask, params_.hough);
  if (!pick.found) {
    det.reason = "no straight edge along the HSV sky mask";
    return det;
  }
  const Line line_p = orient_toward_mask(pick.line, mask);

  // Boundary of the mask's largest region (holes and border points dropped).
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  size_t biggest = 0;
  double area = -1;
  for (size_t i = 0; i < contours.size(); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > area) { area = a; biggest = i; }
  }
  std::vector<cv::Point2d> boundary;
  if (!contours.empty())
    for (auto& q : contours[biggest])
      if (q.x > 0 && q.y > 0 && q.x < mask.cols - 1 && q.y < mask.rows - 1) boundary.emplace_back(q.x, q.y);
  size_t near = 0;
  for (auto& q : boundary) near += std::fabs(line_p.signed_distance(q)) < 2.0;
  const double support = boundary.empty() ? 0.0 : double(near) / double(boundary.size());

  det.has_horizon = true;
  det.line = line_p.mapped(sx, 0.5 * (sx - 1), sy, 0.5 * (sy - 1));
  for (int i : pick.chosen) {
    const auto& s = pick.segments[size_t(i)];
    const auto a = to_input({double(s[0]), double(s[1])}), b = to_input({double(s[2]), double(s[3])});
    det.segments_px.emplace_back(float(a.x), float(a.y), float(b.x), float(b.y));
  }
  double sharpness = 1.0;
  if (params_.edges.enabled) {
    cv::cvtColor(bgr8, gray_, cv::COLOR_BGR2GRAY);
    boundary_in_.clear();
    for (auto& q : boundary)
      if (std::fabs(line_p.signed_distance(q)) < 0.05 * std::max(mask.cols, mask.rows)) boundary_in_.push_back(to_input(q));
    const auto er = refine::refine_on_edges(gray_, det.line, boundary_in_, params_.edges);
    if (er.refined) {
      det.line = er.line;
      det.boundary_px = er.points;
    }
    sharpness = refine::sharpness_factor(er, params_.edges, bgr8.size());
  }
  if (det.boundary_px.empty())
    for (auto& q : boundary)
      if (std::fabs(line_p.signed_distance(q)) < 2.0) det.boundary_px.push_back(to_input(q));
  // Confidence: the chosen segments' agreement with the mask × the share of the mask's boundary
  // the line explains (a patchy mask, blue holes in clouds, explains little) × the edge's
  // sharpness (refine/edge_refine.hpp).
  det.confidence = std::clamp(pick.agreement * support * sharpness, 0.0, 1.0);
  if (prior && prior->valid() && !agrees_with_prior(det.line, *prior, bgr8.size())) det.confidence *= 0.5;
  det.sky_score = frac;
  cv::Moments m = cv::moments(mask, true);
  if (m.m00 > 0) det.sky_centroid_px = to_input({m.m10 / m.m00, m.m01 / m.m00});
  return det;
}

DehazedDetector::DehazedDetector(std::unique_ptr<Detector> inner, DehazeParams p)
    : inner_(std::move(inner)), params_(std::move(p)) {
  params_.validate();
}

Detection DehazedDetector::detect(const cv::Mat& bgr8, const Line* prior) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3) throw Error("dehaze: expected an 8-bit 3-channel image");
  if (!too_small_reason(bgr8.size()).empty()) return inner_->detect(bgr8, prior);
  return inner_->detect(dehaze(bgr8, params_, ws_), prior);
}

}  // namespace horizon::hsv
