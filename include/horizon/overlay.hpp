// Overlays for a person: the detected line (green; a candidate under min_confidence in orange),
// the boundary points it was fitted to, the segments that voted for it, roll, pitch and
// confidence (or the reason there is no horizon), drawn on the frame.
#pragma once

#include "horizon/pipeline.hpp"

#include <opencv2/core.hpp>

#include <string>

namespace horizon {

cv::Mat draw_overlay(const cv::Mat& bgr, const FrameResult& result, const std::string& caption = "");
// The key to those colours, in the top-right corner of `overlay`.
void draw_legend(cv::Mat& overlay);

}  // namespace horizon
