// The processing resolution shared by every detector: frames whose longer side exceeds
// `max_side` are downscaled (area averaging) before detection, and results map back to input
// pixels by x_in = s·x_p + (s − 1)/2 (pixel-centre origin).
#pragma once

#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace horizon {

constexpr int kMinDetectSide = 8;

// Empty when the frame is large enough to detect in; otherwise has_horizon = 0's reason
// (Reason::kImageTooSmall).
std::string too_small_reason(cv::Size input);

// The map between processing pixels (the frame after to_processing_size) and input pixels, per
// axis x_in = s·x_p + (s − 1)/2 with s = input / processing size (pixel-centre origin).
struct ProcessingScale {
  double sx = 1, sy = 1;
  ProcessingScale(cv::Size input, cv::Size processing)
      : sx(double(input.width) / processing.width), sy(double(input.height) / processing.height) {}
  cv::Point2d to_input(cv::Point2d p) const { return {sx * p.x + 0.5 * (sx - 1), sy * p.y + 0.5 * (sy - 1)}; }
  cv::Vec4f segment_to_input(const cv::Vec4f& s) const {
    const cv::Point2d a = to_input({s[0], s[1]}), b = to_input({s[2], s[3]});
    return {float(a.x), float(a.y), float(b.x), float(b.y)};
  }
  Line line_to_input(const Line& l) const { return l.mapped(sx, 0.5 * (sx - 1), sy, 0.5 * (sy - 1)); }
  Line line_to_processing(const Line& l) const {
    return l.mapped(1 / sx, -0.5 * (sx - 1) / sx, 1 / sy, -0.5 * (sy - 1) / sy);
  }
};

// `input` downscaled into `out` when its longer side exceeds max_side (> 0); returns the image to
// work on (`input` itself or `out`). Grey images are averaged over each output pixel's area here
// (integer box sums at integer ratios, separable area weights otherwise), allocating nothing once
// `out` and `scratch` have their size; colour images go to cv::resize(INTER_AREA).
struct DownscaleScratch {              // reused across frames
  std::vector<uint16_t> column_sum16;  // integer ratios: sum of the rows of one output row (ky ≤ 257)
  std::vector<uint32_t> column_sum;    // the same for taller boxes
  std::vector<float> column_acc;       // fractional ratios: area-weighted sum of those rows (× channels)
  std::vector<int> x_first, x_count;   // per output column: first input column and how many
  std::vector<float> x_weight;         // their weights, x_count per output column, in order
};
const cv::Mat& to_processing_size(const cv::Mat& input, int max_side, cv::Mat& out, DownscaleScratch& scratch);
const cv::Mat& to_processing_size(const cv::Mat& input, int max_side, cv::Mat& out);

// Area-average downscale of a CV_8UC1 image to `size` (each side at most the input's).
void downscale_area_u8(const cv::Mat& in, cv::Size size, cv::Mat& out, DownscaleScratch& scratch);

// Area-average downscale of a CV_8UC(n) image to `size` (each side at most the input's), rounded
// to whole grey levels and written as CV_32FC(n) times `scale`: cv::resize(INTER_AREA) of the
// 8-bit image (±1 level where a mean falls on a half), converted to float times `scale`.
// Allocates nothing once `out` and `scratch` have their size.
void downscale_area_f32(const cv::Mat& in, cv::Size size, float scale, cv::Mat& out, DownscaleScratch& scratch);

// The median of the ksize × ksize window around each pixel of a CV_8UC1 image (ksize odd ≥ 1),
// borders replicated: cv::medianBlur's output (tests/test_segment.cpp compares them), by Huang's
// sliding histogram — a 256-bin histogram swept along each row, the median tracked by its rank
// as columns leave and enter (bench/: BM_HsvStage compares it with cv::medianBlur). `padded`
// holds the bordered copy of the image between calls.
void median_blur_u8(const cv::Mat& src, int ksize, cv::Mat& dst, std::vector<uint8_t>& padded);

// Every byte of a CV_8U matrix set to `value` (cv::Mat::setTo allocates for its scalar on each call).
void fill_u8(cv::Mat& m, uint8_t value);

// Otsu's threshold of a CV_8U image: the grey level that maximises the between-class variance,
// the value cv::threshold(…, THRESH_OTSU) returns, without writing a thresholded image.
double otsu_threshold(const cv::Mat& gray8);

}  // namespace horizon
