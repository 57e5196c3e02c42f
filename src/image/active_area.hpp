// The active image area: the part of a frame inside constant bars (letterbox and pillarbox, a
// DVR's border, a 4:3 sensor in a 16:9 stream). Bars come in pairs: a strip along one edge and a
// strip along the opposite edge, each line of them one colour across the frame, the two of one
// colour. A single constant strip is not taken for a bar (an overexposed sky fills the top rows
// with one value too).
#pragma once

#include <opencv2/core.hpp>

namespace horizon {

struct ActiveAreaParams {
  int tolerance = 12;              // luminance levels a bar's pixels may stray from its colour
  double outlier_fraction = 0.02;  // share of the pixels of a bar's edge lines allowed beyond that (ringing)
  double glyph_fraction = 0.12;    // the same inward, where OSD glyphs may be drawn over the bar
  int min_bar_px = 2;              // thinner strips are not bars
  double max_bar_fraction = 0.35;  // the two bars of an axis cover at most this share of its length
};

// The active area of an 8-bit BGR frame, in its pixels: the whole frame when it has no bars.
// It follows each bar inward over up to max_bar_fraction of the axis: on a frame with bars
// this reads a large part of the frame.
cv::Rect find_active_area(const cv::Mat& bgr8, const ActiveAreaParams& params = {});

// Whether `area`, found by find_active_area on an earlier frame of the same size, still fits
// `bgr8`, reading a few lines per side: each bar still starts at its edge and still reaches the
// area (the line next to the area is of the bar's colour), and has not grown (the area's own
// first line is not); on an axis without bars, the edges still do not start a pair of bars.
// A false answer means: search again.
bool active_area_holds(const cv::Mat& bgr8, const cv::Rect& area, const ActiveAreaParams& params = {});

}  // namespace horizon
