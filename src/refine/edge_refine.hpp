// Beyond the papers: place the sky-ground boundary on the image's own edge, at input resolution.
// Shared by every detection method (GHLD and HSV both end with it in their default presets).
//
// The graph segmentation lets the sky component run a few pixels into the hazy band above distant
// terrain (the slow intensity change of III-A property 3), so the component's boundary lies
// below where the sky ends. For each boundary point we read the grey-level profile along the
// line's normal, from R pixels into the sky to R pixels into the ground, take the sky level and
// the ground level at the two ends (medians of the outer 40 %), and move the point to the first
// place, coming from the sky, where the profile has left the sky level by `departure` of the
// sky-ground contrast (linear interpolation between samples: sub-pixel). Points without contrast
// are dropped. The line is then refitted by total least squares on the moved points with a
// shrinking band (3·robust σ), so curved parts of the boundary still count as they do in the
// usual labels, while far outliers do not.
#pragma once

#include "horizon/detector.hpp"

#include "geometry/line_fit.hpp"
#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <vector>

namespace horizon::refine {

struct EdgeRefineResult {
  bool found = false;
  Line line;  // input pixels, sky on the positive side
  // The band fit's line, before the floor (EdgeRefineParams::floor_quantile): the one the
  // boundary's geometry (its residual, its span) is measured against.
  Line band_line;
  std::vector<cv::Point2d> points;  // the moved boundary points the line was fitted to
  bool glare_pocket = false;        // the band fit left out a glare pocket (fit_moved)
  // Median width of the sky-to-ground transition along the normal: from the departure crossing
  // to where the profile has covered (1 − departure) of the contrast, in pixels. A sharp edge is
  // a few pixels wide; aerial haze spreads it, and the true horizon can then lie anywhere in it.
  // Without a glare pocket's profiles, whose width is the glare's fall-off.
  double transition_px = 0;
};

// 1 − transition_px / (width_tolerance · image height), clamped to [0, 1].
double sharpness_factor(const EdgeRefineResult& r, const EdgeRefineParams& p, cv::Size image);

struct EdgeRefineWorkspace {  // reused across frames
  std::vector<float> profile, tmp;
  std::vector<std::array<double, 2>> prefix, inverse;
  std::vector<cv::Point2d> moved, centred, second_points;
  // The transitions' widths (every moved point) and the σ of the places (every fourth profile).
  std::vector<double> widths, noises;
  std::vector<cv::Point2d> unclipped, clipped;  // the moved points whose sky is not, and is, clipped
  std::vector<double> unclipped_widths;         // the transitions' widths of `unclipped`
  std::vector<cv::Point2d> rest_inliers;        // the band fit's without the clipped points
  std::vector<double> residuals;
  BandFitWorkspace band_fit;
  FloorFitWorkspace floor_fit;
};

// What marks the edge on a profile.
enum class EdgeSide : uint8_t {
  // Daylight: the departure from the sky's level (aerial haze fades the ground into the sky,
  // not the sky).
  kSky,
  // A cold thermal sky, whose radiance climbs all the way to the horizon, over a ground or a sea
  // that may be brighter or darker just below it: the break between two smooth runs, whatever
  // its sign, sought twice (the second time centred on the first line).
  kGround,
};

// `gray8`: the input frame's grey image; `line`, `boundary`: in the same pixels. Fills `out`
// (its points keep their capacity).
void refine_on_edges(const cv::Mat& gray8, const Line& line, const std::vector<cv::Point2d>& boundary,
                     const EdgeRefineParams& params, EdgeRefineWorkspace& ws, EdgeRefineResult& out,
                     EdgeSide from = EdgeSide::kSky);
EdgeRefineResult refine_on_edges(const cv::Mat& gray8, const Line& line, const std::vector<cv::Point2d>& boundary,
                                 const EdgeRefineParams& params, EdgeSide from = EdgeSide::kSky);

}  // namespace horizon::refine
