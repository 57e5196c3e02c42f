// Line fitting helpers shared by every detection method.
#pragma once

#include "horizon/angles.hpp"
#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace horizon {

// Total-least-squares line through points (orientation arbitrary). Requires ≥ 2 distinct points.
std::optional<Line> fit_line_tls(const std::vector<cv::Point2d>& pts);

// The sky fraction of `sky_mask` (CV_8U, non-zero = sky, in the line's pixels) on each side of
// `line`, sampled on a grid of about 64 × 64 points (every pixel below 128 px); points on the
// line count as negative.
struct SkyBySide {
  double positive = 0, negative = 0;
};
SkyBySide sky_by_side(const Line& line, const cv::Mat& sky_mask);

// Orient `line` so that its positive side is the side with the larger sky fraction.
Line orient_toward_mask(const Line& line, const cv::Mat& sky_mask);

// The fraction of `points` within `max_distance_px` of `line` (0 for no points): how much of
// the sky-ground boundary the line explains.
double boundary_support(const Line& line, const std::vector<cv::Point2d>& points, double max_distance_px = 2.0);

// Whether a detected line agrees with a prior: angles within `max_angle_deg` and the lines within
// `max_offset_fraction` of the image height of each other at the image centre, sky on the same side.
bool agrees_with_prior(const Line& detected, const Line& prior, cv::Size image, double max_angle_deg = 10.0,
                       double max_offset_fraction = 0.1);

// Total least squares in a shrinking band: from `start`, `iterations` times, the TLS line of the
// points within the band, the band then 3 × the robust σ of the residuals (1.4826·MAD), at least
// `min_band_px`. An iteration with fewer than `min_points` points, or (min_span_px > 0) whose
// points span less than `min_span_px` along the refit, ends the loop and keeps the line before.
struct BandFitParams {
  int iterations = 3;
  double first_band_px = 20.0;
  double min_band_px = 12.0;
  size_t min_points = 8;
  double min_span_px = 0;  // 0 = no span check
};
struct BandFitWorkspace {  // reused across calls
  std::vector<cv::Point2d> pts;
  std::vector<double> res;
};
// Returns whether any iteration was accepted; `line` is then the last accepted refit (its
// orientation arbitrary) and `inliers` its points. Otherwise both are left as they were.
bool fit_line_in_shrinking_band(const std::vector<cv::Point2d>& points, const BandFitParams& params,
                                BandFitWorkspace& ws, Line& line, std::vector<cv::Point2d>& inliers);

// The 1σ of a line fitted to `points`, by the delete-one-block jackknife: the points are cut
// into `blocks` equal lengths along `line`, the line refitted without each block in turn
// (least squares of the residuals r = α + β·t, t along the line from the points' centroid), and
// the spread of the refits scaled by (K − 1)/K over the K blocks that hold points. Blocks keep
// neighbouring points together, so noise correlated along the boundary (a ragged skyline,
// compression blocks) widens σ as it should, where the textbook formula would take every point
// as independent; noise correlated over more than a block is undercounted. The boundary's bend
// (r's least-squares t² term) is taken out first. An error common to all points (a bias of the
// edge's place: blur, haze, the height of clutter) is not seen.
struct LineFitSigma {
  bool valid = false;     // at least 4 non-empty blocks and a finite spread
  double angle_rad = 0;   // σ of the line's direction
  double offset_px = 0;   // σ of its place along the normal, at `centre_px`
  cv::Point2d centre_px;  // the points' centroid, where angle and offset are uncorrelated
};
LineFitSigma line_fit_sigma(const std::vector<cv::Point2d>& points, const Line& line, int blocks = 16);

// The line under a skyline's clutter. Whatever stands on the ground (trees, buildings, masts)
// hides sky above the horizon and never shows sky below it, so the sky's boundary lies on or
// above the horizon: the horizon runs along the boundary's floor, not through its middle. The
// line keeps `start`'s direction (the skyline's general direction, from all of it) and is moved
// to the `quantile` of the points' distances from it, over the points not farther than
// `ground_band_px` on its ground side (the segmentation's leaks), once the distances' bend (their
// least-squares t² term: a lens's distortion, the Earth's curve) is taken out. The edge's own noise puts a
// clean boundary's quantile z·σ below its middle (z the normal quantile), so the line is moved
// back by z·σ, with σ from the differences of neighbouring points along the line (clutter makes
// few of them large): a clean edge's line stays where it was, a ragged one's moves onto what
// shows between the clutter.
struct FloorFitParams {
  double quantile = 0.1;  // the share of the boundary taken to show the horizon itself
  double ground_band_px = 3.0;
};
struct FloorFitWorkspace {                    // reused across calls
  std::vector<std::pair<double, double>> tr;  // (t, r) of the points kept
  std::vector<double> values;
};
struct FloorFit {
  bool valid = false;
  Line line;            // parallel to `start`, sky on its positive side
  double shift_px = 0;  // from `start`, toward the ground when negative
  double noise_px = 0;  // σ of the edge's noise
};
FloorFit fit_line_floor(const std::vector<cv::Point2d>& points, const Line& start, const FloorFitParams& params,
                        FloorFitWorkspace& ws);

}  // namespace horizon
