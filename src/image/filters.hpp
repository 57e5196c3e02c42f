// Filters on float images for the dehazing front end (image/dehaze.hpp). Each computes what the
// OpenCV call named beside it computes, into the caller's buffers: OpenCV's filters build their
// kernels, filter engines and row buffers on every call, so a frame that takes the dehazed pass
// would allocate on every frame. Here a steady frame size allocates nothing.
// tests/test_processing.cpp compares each with its OpenCV call.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace horizon {

struct FilterScratch {                  // reused across calls
  cv::Mat blur_pass, min_pass;          // the first (horizontal) pass of each separable filter
  std::vector<float> line;              // one row with its border, channels interleaved
  std::vector<float> kernel;            // the Gaussian's taps
  std::vector<int> x_offset, y_row;     // bilinear: left input sample (× channels) and upper row
  std::vector<float> x_alpha, y_alpha;  // bilinear: the weight of the right and the lower sample
  std::vector<float> upper, lower;      // bilinear: the two input rows, resampled along x
};

// cv::GaussianBlur(img, img, cv::Size(), sigma, sigma, cv::BORDER_REFLECT) of a CV_32FC(n) image,
// in place: the kernel OpenCV takes for a float image (ksize = round(8σ + 1) | 1, taps
// exp(−x²/2σ²) normalised), applied along rows and then columns.
void gaussian_blur_f32(cv::Mat& img, double sigma, FilterScratch& scratch);

// cv::erode(src, dst, cv::getStructuringElement(cv::MORPH_RECT, {patch, patch})) of a CV_32FC1
// image: the minimum over the patch × patch window centred on each pixel (patch odd), the window
// cut at the image's edges (OpenCV's default border for erosion).
void min_filter_f32(const cv::Mat& src, int patch, cv::Mat& dst, FilterScratch& scratch);

// cv::resize(src, dst, size, 0, 0, cv::INTER_LINEAR) of a CV_32FC(n) image: sample centres
// x_in = (x_out + ½)·in/out − ½, clamped to the first and last sample.
void resize_linear_f32(const cv::Mat& src, cv::Size size, cv::Mat& dst, FilterScratch& scratch);

// cv::equalizeHist of a CV_8UC1 image, in place.
void equalize_hist_u8(cv::Mat& img);

// Adds the n values p[0], p[stride], … p[(n − 1)·stride] to the 256-bin histogram `hist`.
void add_histogram_u8(const uint8_t* p, int n, int stride, int hist[256]);

}  // namespace horizon
