#include "image/processing.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cfloat>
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

double otsu_threshold(const cv::Mat& gray8) {
  CV_Assert(gray8.type() == CV_8UC1);
  uint32_t h[256] = {};
  for (int y = 0; y < gray8.rows; ++y) {
    const uint8_t* r = gray8.ptr<uint8_t>(y);
    for (int x = 0; x < gray8.cols; ++x) ++h[r[x]];
  }
  const double total = double(gray8.total());
  if (total == 0) return 0;
  // The same recursion and tie rules as OpenCV's getThreshVal_Otsu_8u (first maximum wins).
  const double scale = 1.0 / total;
  double mu = 0;
  for (int i = 0; i < 256; ++i) mu += i * double(h[i]);
  mu *= scale;
  double mu1 = 0, q1 = 0, max_sigma = 0, max_val = 0;
  for (int i = 0; i < 256; ++i) {
    const double p_i = h[i] * scale;
    mu1 *= q1;
    q1 += p_i;
    const double q2 = 1.0 - q1;
    if (std::min(q1, q2) < FLT_EPSILON || std::max(q1, q2) > 1.0 - FLT_EPSILON) continue;
    mu1 = (mu1 + i * p_i) / q1;
    const double mu2 = (mu - q1 * mu1) / q2;
    const double sigma = q1 * q2 * (mu1 - mu2) * (mu1 - mu2);
    if (sigma > max_sigma) {
      max_sigma = sigma;
      max_val = i;
    }
  }
  return max_val;
}

}  // namespace horizon
