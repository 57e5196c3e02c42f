// The processing resolution shared by every detector: frames whose longer side exceeds
// `max_side` are downscaled (area averaging) before detection, and results map back to input
// pixels by x_in = s·x_p + (s − 1)/2 (pixel-centre origin).
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace horizon {

constexpr int kMinDetectSide = 8;

// Empty when the frame is large enough to detect in; otherwise has_horizon = 0's reason.
std::string too_small_reason(cv::Size input);

// `input` downscaled into `out` when its longer side exceeds max_side (> 0); returns the image to
// work on (`input` itself or `out`).
const cv::Mat& to_processing_size(const cv::Mat& input, int max_side, cv::Mat& out);

// Otsu's threshold of a CV_8U image: the grey level that maximises the between-class variance,
// the value cv::threshold(…, THRESH_OTSU) returns, without writing a thresholded image.
double otsu_threshold(const cv::Mat& gray8);

}  // namespace horizon
