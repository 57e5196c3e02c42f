// Beyond the paper: sky that a straight line leaves on its ground side.
//
// In a pinhole's frame the horizon is a straight line and all of the sky lies on one side of it.
// A border component beyond the line that looks like the sky the line was fitted to (as bright,
// the same colour) and reaches an edge of the frame that the sky reaches too is sky the line does
// not explain. Under a wide lens with no calibration the horizon curves, and a thin sky then shows
// in two corners along one edge that no straight line joins: the line through one of them is
// wrong, however straight and sharp its edge. Bright ground (a field, a roof, snow) differs from
// the sky in colour or level, or lies on the frame's far side from it, where the ground is.
#pragma once

#include "horizon/ghld.hpp"
#include "horizon/types.hpp"

#include "ghld/cascade.hpp"
#include "ghld/segment.hpp"
#include "image/processing.hpp"

#include <opencv2/core.hpp>

namespace horizon::ghld {

struct SkyBeyond {
  bool found = false;
  double size_fraction = 0;  // the piece's share of the processing image
  double distance = 0;       // its centroid's distance beyond the line, × the processing height
};

// The piece of `seg` most like the sky beyond `line` (processing pixels, sky positive) under
// `params`, if any: a border component outside `sky_mask` (CV_8U over `gray8`, the processing
// image) that passes the tests of SkyBeyondParams. `bgr8` is the input frame, `scale` maps
// processing pixels onto it (colours are read there).
SkyBeyond find_sky_beyond(const Segmentation& seg, const CascadeResult& cascade, const cv::Mat& gray8,
                          const cv::Mat& sky_mask, const Line& line, const cv::Mat& bgr8, const ProcessingScale& scale,
                          const SkyBeyondParams& params);

}  // namespace horizon::ghld
