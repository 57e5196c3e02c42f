#include "horizon/image.hpp"

#include "horizon/types.hpp"

#include <opencv2/imgproc.hpp>

namespace horizon {

cv::Mat to_bgr8(const cv::Mat& img, const std::string& what) {
  if (img.empty()) throw Error(what + ": empty image");
  cv::Mat depth8;
  switch (img.depth()) {
    case CV_8U: depth8 = img; break;
    case CV_8S: img.convertTo(depth8, CV_8U, 1.0, 128); break;
    case CV_16U: img.convertTo(depth8, CV_8U, 1.0 / 257.0); break;
    case CV_16S: img.convertTo(depth8, CV_8U, 1.0 / 257.0, 128); break;
    case CV_32F:
    case CV_64F: {
      cv::Mat clean;
      img.convertTo(clean, CV_32F);
      cv::patchNaNs(clean, 0.0);
      clean.convertTo(depth8, CV_8U, 255.0);
      break;
    }
    default: throw Error(what + ": unsupported pixel depth (expected 8-bit, 16-bit or float)");
  }
  cv::Mat bgr;
  switch (depth8.channels()) {
    case 1: cv::cvtColor(depth8, bgr, cv::COLOR_GRAY2BGR); break;
    case 3: bgr = depth8; break;
    case 4: cv::cvtColor(depth8, bgr, cv::COLOR_BGRA2BGR); break;
    default: throw Error(what + ": " + std::to_string(depth8.channels()) + " channels (expected 1, 3 or 4)");
  }
  return bgr;
}

}  // namespace horizon
