// Beyond the paper: grow the sky component over its sky-like neighbours.
//
// The modified segmentation often splits a cloudy sky into several components (clouds, blue
// sky, a hazy band at the horizon). The cascade (III-C) keeps one of them, and its boundary with
// the next sky component then looks like a horizon. Here the chosen component absorbs, breadth
// first, every adjacent component whose mean grey level is at least the Otsu threshold of the
// frame (the global sky/ground split) and whose texture (mean absolute grey-level difference
// between 4-neighbours) is at most `max_texture` — sky is bright and smooth, ground is darker or
// textured. The paper preset does not grow (max_rounds = 0).
#pragma once

#include "ghld/cascade.hpp"
#include "ghld/segment.hpp"

#include <opencv2/core.hpp>

namespace horizon::ghld {

struct SkyGrowParams {
  bool enabled = false;
  double max_texture = 6.0;     // grey levels per pixel step; the sky's is typically < 3
  double otsu_margin = 0.0;     // grey levels added to the Otsu threshold
  void validate() const;
};

// Returns the sky mask (CV_8U, 255 = sky) of the chosen component and the components it absorbed.
cv::Mat grow_sky(const Segmentation& seg, const cv::Mat& gray8, const CascadeResult& cascade,
                 const SkyGrowParams& params);

}  // namespace horizon::ghld
