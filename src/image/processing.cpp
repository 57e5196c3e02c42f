#include "image/processing.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace horizon {

std::string too_small_reason(cv::Size s) {
  if (s.width >= kMinDetectSide && s.height >= kMinDetectSide) return "";
  return "image too small (" + std::to_string(s.width) + "x" + std::to_string(s.height) + " px; at least " +
         std::to_string(kMinDetectSide) + "x" + std::to_string(kMinDetectSide) + " expected)";
}

const cv::Mat& to_processing_size(const cv::Mat& input, int max_side, cv::Mat& out) {
  const int longer = std::max(input.cols, input.rows);
  if (max_side <= 0 || longer <= max_side) return input;
  const double f = double(max_side) / longer;
  const cv::Size ps(std::max(kMinDetectSide, int(std::lround(input.cols * f))),
                    std::max(kMinDetectSide, int(std::lround(input.rows * f))));
  cv::resize(input, out, ps, 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace horizon
