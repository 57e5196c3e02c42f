// Decoding and normalising input images at the library's edge.
#pragma once

#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <string>

namespace horizon {

// Any image OpenCV can hold (grey, BGR, BGRA; 8-bit, 16-bit or float) as 8-bit BGR.
// 16-bit (thermal and machine-vision cameras) is stretched between its 0.5 % and 99.5 %
// percentiles, as a thermal camera's automatic gain does; float is taken as [0, 1]. Throws horizon::Error naming `what`
// for an empty image or an unsupported type.
cv::Mat to_bgr8(const cv::Mat& image, const std::string& what = "image");

// The band an image's own format tells, before to_bgr8: a single-channel 16-bit image is what a
// radiometric thermal core gives (its counts rise with the scene's radiance, so it is white-hot),
// kThermal; any other format tells nothing, kUnknown. A 16-bit monochrome visible camera gives the
// same format: say its band (DetectorOptions::band, a camera file's spectral_band).
SpectralBand band_of_image(const cv::Mat& image);

}  // namespace horizon
