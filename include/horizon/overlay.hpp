// Overlays for a person: the detected line, the boundary points it was fitted to, the segments
// that voted for it, roll, pitch and confidence, drawn on the frame.
#pragma once

#include "horizon/pipeline.hpp"

#include <opencv2/core.hpp>

#include <string>

namespace horizon {

cv::Mat draw_overlay(const cv::Mat& bgr, const FrameResult& result, const std::string& caption = "");

}  // namespace horizon
