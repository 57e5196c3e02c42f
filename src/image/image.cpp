#include "horizon/image.hpp"

#include "horizon/types.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace horizon {

namespace {
// A thermal camera's automatic gain: the grey levels between the low and high percentiles of
// the frame (every channel) stretched over 0–255, the tails clipped. A radiometric frame spans a
// few hundred of the 65536 counts, so a fixed scale would leave it a flat grey.
cv::Mat stretch16_to_8(const cv::Mat& img16u) {
  constexpr double kTail = 0.005;  // fraction clipped at each end
  std::vector<uint32_t> hist(65536, 0);
  const cv::Mat flat = img16u.isContinuous() ? img16u.reshape(1, 1) : img16u.clone().reshape(1, 1);
  const uint16_t* v = flat.ptr<uint16_t>(0);
  const size_t n = flat.total();
  for (size_t i = 0; i < n; ++i) ++hist[v[i]];
  const auto percentile = [&](double q) {
    const double want = q * double(n);
    double acc = 0;
    for (int k = 0; k < 65536; ++k)
      if ((acc += hist[size_t(k)]) > want) return k;
    return 65535;
  };
  const int lo = percentile(kTail), hi = std::max(percentile(1.0 - kTail), lo + 1);
  cv::Mat out;
  const double alpha = 255.0 / double(hi - lo);
  img16u.convertTo(out, CV_8U, alpha, -alpha * lo);  // saturating
  return out;
}
}  // namespace

cv::Mat to_bgr8(const cv::Mat& img, const std::string& what) {
  if (img.empty()) throw Error(what + ": empty image");
  cv::Mat depth8;
  switch (img.depth()) {
    case CV_8U: depth8 = img; break;
    case CV_8S: img.convertTo(depth8, CV_8U, 1.0, 128); break;
    case CV_16U: depth8 = stretch16_to_8(img); break;
    case CV_16S: {
      cv::Mat shifted;
      img.convertTo(shifted, CV_16U, 1.0, 32768);
      depth8 = stretch16_to_8(shifted);
      break;
    }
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

SpectralBand band_of_image(const cv::Mat& image) {
  return image.type() == CV_16UC1 ? SpectralBand::kThermal : SpectralBand::kUnknown;
}

}  // namespace horizon
