#include "ghld/detector.hpp"
#include "image/processing.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace horizon::ghld {

double smoothness_factor(const cv::Mat& gray8, const cv::Mat& sky_mask) {
  // Mean absolute difference between horizontal and vertical neighbours, inside and outside.
  // Integer sums (exact, as the double sums they replace were) without a branch on the mask:
  // the loop vectorises.
  int64_t all = 0, in = 0, n_in = 0;
  for (int y = 0; y + 1 < gray8.rows; ++y) {
    const uint8_t* g = gray8.ptr<uint8_t>(y);
    const uint8_t* gd = gray8.ptr<uint8_t>(y + 1);
    const uint8_t* m = sky_mask.ptr<uint8_t>(y);
    int64_t row_all = 0, row_in = 0, row_n_in = 0;
    const int n = gray8.cols - 1;
    for (int x = 0; x < n; ++x) {
      const int32_t d = std::abs(int32_t(g[x + 1]) - int32_t(g[x])) + std::abs(int32_t(gd[x]) - int32_t(g[x]));
      const int64_t inside = -int64_t(m[x] != 0);  // all ones inside the mask
      row_all += d;
      row_in += d & inside;
      row_n_in -= inside;
    }
    all += row_all;
    in += row_in;
    n_in += row_n_in;
  }
  const int64_t n_all = int64_t(std::max(gray8.rows - 1, 0)) * std::max(gray8.cols - 1, 0);
  const int64_t out = all - in, n_out = n_all - n_in;
  if (n_in == 0 || n_out == 0) return 0.0;
  const double t_sky = double(in) / double(n_in), t_ground = double(out) / double(n_out);
  if (t_ground <= 1e-9) return 0.0;  // nothing to tell them apart
  return std::clamp(3.0 * (1.0 - t_sky / t_ground), 0.0, 1.0);
}

GhldParams GhldParams::paper() { return GhldParams{}; }

GhldParams GhldParams::tuned() {
  GhldParams p;
  p.line.refine_iterations = 3;          // beyond the paper: TLS on the boundary (line_extract.hpp)
  p.cascade.score_over_survivors = true;  // beyond the paper: see cascade.hpp
  p.grow.enabled = true;                  // beyond the paper: see sky_grow.hpp
  p.edges.enabled = true;                 // beyond the paper: see edge_refine.hpp
  // Coarse to fine: segment at 160 px and place the line on the input frame's own edges. On the
  // dev set as accurate as the full-resolution path (98.2 % / 0.393° against 98.5 % / 0.406°;
  // 240 px: 98.8 % / 0.397°, 120 px: 97.4 % / 0.471°), on rendered sets the same or better, and
  // 2.2× cheaper than 240 px (the paper's onboard size, IV-C).
  p.process_max_side = 160;
  return p;
}

void GhldParams::validate() const {
  segment.validate();
  cascade.validate();
  grow.validate();
  edges.validate();
  line.validate();
}

GhldDetector::GhldDetector(GhldParams params) : params_(std::move(params)) { params_.validate(); }

Detection GhldDetector::detect(const cv::Mat& bgr8, const Line* prior) {
  Detection det;
  detect_into(bgr8, prior, det);
  return det;
}

void GhldDetector::detect_into(const cv::Mat& bgr8, const Line* prior, Detection& det) {
  // Reset everything but the buffers.
  det.has_horizon = false;
  det.line = Line{};
  det.confidence = 0.0;
  det.reason.clear();
  det.mask_scale = 1.0;
  det.boundary_px.clear();
  det.segments_px.clear();
  det.sky_score = 0.0;
  det.sky_centroid_px = {0, 0};
  if (bgr8.empty() || bgr8.type() != CV_8UC3) throw Error("GHLD: expected an 8-bit 3-channel image");
  det.reason = too_small_reason(bgr8.size());
  if (!det.reason.empty()) {
    det.sky_mask.release();
    return;
  }
  cv::cvtColor(bgr8, gray_, cv::COLOR_BGR2GRAY);
  const cv::Mat* work = &to_processing_size(gray_, params_.process_max_side, small_, resize_scratch_);
  const double sx = double(bgr8.cols) / work->cols, sy = double(bgr8.rows) / work->rows;
  auto to_input = [&](cv::Point2d p) { return cv::Point2d(sx * p.x + 0.5 * (sx - 1), sy * p.y + 0.5 * (sy - 1)); };

  // Stage 1 (III-B).
  seg_ = segment_graph(*work, params_.segment, seg_ws_);
  // Stage 2 (III-C).
  cascade_filter(seg_, *work, params_.cascade, cascade_ws_, cascade_);
  if (!cascade_.found) {
    det.reason = cascade_.reason;
    det.sky_mask.release();
    return;
  }
  grow_sky(seg_, *work, cascade_, params_.grow, grow_ws_, det.sky_mask);
  det.mask_scale = sx;
  det.sky_score = cascade_.sky.score;
  det.sky_centroid_px = to_input(cascade_.sky.centroid);

  // Stage 3 (III-D).
  // The prior in processing pixels (x_p = (x_in − t)/s).
  std::optional<Line> prior_p;
  if (prior && prior->valid()) prior_p = prior->mapped(1 / sx, -0.5 * (sx - 1) / sx, 1 / sy, -0.5 * (sy - 1) / sy);
  LineResult& lr = line_;
  extract_horizon_line(det.sky_mask, params_.line, line_ws_, prior_p ? &*prior_p : nullptr, lr);
  if (!lr.found) {
    det.reason = lr.reason;
    return;
  }
  det.has_horizon = true;
  det.line = lr.line.mapped(sx, 0.5 * (sx - 1), sy, 0.5 * (sy - 1));
  double sharpness = 1.0;
  if (params_.edges.enabled) {
    // On the input frame's own edges, at its resolution (edge_refine.hpp).
    boundary_in_.clear();
    for (auto& p : lr.boundary) boundary_in_.push_back(to_input(p));
    refine::refine_on_edges(gray_, det.line, boundary_in_, params_.edges, edge_ws_, edge_);
    if (edge_.refined) {
      det.line = edge_.line;
      det.boundary_px = edge_.points;
    }
    sharpness = refine::sharpness_factor(edge_, params_.edges, bgr8.size());
  }
  if (det.boundary_px.empty()) {
    for (auto& p : lr.inliers) det.boundary_px.push_back(to_input(p));
  }
  for (int i : lr.ransac_inliers) {
    const auto& s = lr.segments[size_t(i)];
    const auto a = to_input({s[0], s[1]}), b = to_input({s[2], s[3]});
    det.segments_px.emplace_back(float(a.x), float(a.y), float(b.x), float(b.y));
  }
  // Confidence: how sky-like the component is (its score (3), ≥ Thr_score), times how much of
  // its boundary the line explains (a ragged tree line or a wrong component explains little),
  // times how much smoother it is than the rest (sky is smooth; a bright field is not), times
  // how sharp the edge is (a hazy transition leaves the true horizon's position uncertain).
  det.confidence = std::clamp(det.sky_score * lr.support * smoothness_factor(*work, det.sky_mask) * sharpness, 0.0, 1.0);
  if (prior && prior->valid() && !agrees_with_prior(det.line, *prior, bgr8.size())) det.confidence *= 0.5;
}

}  // namespace horizon::ghld
