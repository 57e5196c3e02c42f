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
// The extent of `pts` along `line`'s direction, in their units (0 for none).
double span_along(const Line& line, const std::vector<cv::Point2d>& pts);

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
// above the horizon: the horizon runs along the boundary's floor, not through its middle.
//
// The floor keeps `start`'s direction (the skyline's general direction, from all of it) and is
// moved to the `quantile` of the points' distances from it, over the points not farther than
// `ground_band_px` on its ground side (the segmentation's leaks), once the distances' bend (their
// least-squares t² term: a lens's distortion, the Earth's curve) is taken out. The edge's own
// noise puts a clean boundary's quantile z·σ below its middle (z the normal quantile), so the
// line is moved back by z·σ, with σ from the differences of neighbouring points along the line
// (or the image's own noise at the edge, edge_noise_px, where that is smaller): a clean edge's
// line stays where it was, a ragged one's moves onto what shows between the clutter.
//
// Where the horizon shows along a stretch (a clearing, a gap between buildings) while the
// clutter elsewhere tilts the general direction, the floor turns onto that stretch
// (max_tilt > 0): the straight run of points that lies under all but the quantile's share of
// the boundary, ends where clutter stands up steeply from it, and holds the most points on its
// line (at least min_support of them, and more than the parallel floor holds), refitted
// through the points on it. A boundary that the parallel floor already fits (clean_support of
// its points on it) is not turned.
struct FloorFitParams {
  double quantile = 0.1;  // the share of the boundary taken to show the horizon itself
  double ground_band_px = 3.0;
  // σ of the points' places from the image's grey-level noise, measured on the edge's profiles
  // (< 0: not measured). The neighbour differences also hold the clutter's roughness (a
  // forest's crowns, a few pixels apart, make them large), so σ is the smaller of the two.
  double edge_noise_px = -1;
  double max_tilt = 0.0;        // tan of the largest turn from `start`; 0 keeps its direction
  double support_sigmas = 2.0;  // a point lies on the floor within tol = this × σ …
  double min_noise_px = 0.5;    // … with σ at least this (a sub-pixel edge's own quantisation)
  int window = 8;               // neighbouring points that propose a stretch (RMS ≤ tol / 2)
  double min_support = 0.2;     // the share of the points a stretch's line must hold
  double clean_support = 0.8;   // a parallel floor holding this share is not turned
  double end_rise_tols = 4.0;   // clutter at a stretch's end rises more than this × tol …
  int end_look = 2;             // … within this many points beyond it
};
struct FloorFitWorkspace {                    // reused across calls
  std::vector<std::pair<double, double>> tr;  // (t, r) of the points kept, sorted by t
  std::vector<double> values, raw, tc, tmp;   // r less the bend, r, t − its mean, scratch
};
struct FloorFit {
  bool valid = false;
  Line line;            // sky on its positive side
  double shift_px = 0;  // from `start` at the points' mean t, toward the ground when negative
  double tilt_rad = 0;  // its turn from `start`'s direction (0 unless turned onto a stretch)
  double noise_px = 0;  // σ of the edge's noise
  double support = 0;   // share of the points within tol of the line
};
FloorFit fit_line_floor(const std::vector<cv::Point2d>& points, const Line& start, const FloorFitParams& params,
                        FloorFitWorkspace& ws);

}  // namespace horizon
