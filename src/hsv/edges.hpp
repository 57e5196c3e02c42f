// Adaptive bilateral Canny and progressive probabilistic Hough (Section 2.3 of seed 001).
//
// Adaptive bilateral filter, our rule for "σ's adapted to the local noise and contrast":
//   noise σ_n  = Immerkær's estimate, sqrt(π/2)/(6(W−2)(H−2)) · Σ|I * N| with the 3 × 3 mask
//                N = [1 −2 1; −2 4 −2; 1 −2 1];
//   σ_color    = max(color_min, color_per_noise · σ_n, color_per_contrast · std(I));
//   σ_space    = space_fraction × the longer image side, in [2, 8] px; diameter 2·⌈2σ_space⌉+1 ≤ 15.
// Canny thresholds from the gradient's statistics: over the pixels whose Sobel magnitude is
// non-zero, T_h = the `high_percentile` (70 %) of the magnitudes but at most 95 % of the largest
// (so that a clean step, all of one magnitude, still passes), T_l = low_ratio · T_h (0.4, in
// Canny's recommended 2:1–3:1 band).
// PPHT: cv::HoughLinesP with ρ = 1 px, θ = 1°, votes ≥ 5 % of the longer side, segments at
// least 8 % of it, gaps up to 2 %.
// Picking the horizon: each segment scores its length × its agreement with the sky mask (the
// fraction of points along it where the mask differs 3 px to either side); the best segment and
// the segments collinear with it (≤ 3°, endpoints ≤ 3 px) are fitted by TLS: one line over the
// whole image.
#pragma once

#include "horizon/hsv.hpp"

#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace horizon::hsv {

double noise_sigma_immerkaer(const cv::Mat& gray8);

// cv::bilateralFilter(gray8, out, d, sigma_color, sigma_space) with its default border, computed
// only on the rows whose d × d windows are not all one value: a row whose window rows are
// constant rows of one value keeps it (every weight multiplies the same value). On the binary
// sky mask this is the band of rows the boundary crosses, not the whole frame. The filtered
// rows run through cv::bilateralFilter on a full-width view of the image, so they see the same
// neighbours and take the same code path per column: the output is identical
// (tests/test_hsv.cpp compares them).
void bilateral_filter_rows_u8(const cv::Mat& gray8, int d, double sigma_color, double sigma_space, cv::Mat& out);

struct CannyResult {
  cv::Mat edges;  // CV_8U, 255 on edges
  double sigma_color = 0, sigma_space = 0, low = 0, high = 0;
};
CannyResult adaptive_bilateral_canny(const cv::Mat& gray8, const CannyParams& params);

struct HoughPick {
  bool found = false;
  Line line;                        // orientation arbitrary (orient with the mask afterwards)
  std::vector<cv::Vec4i> segments;  // all PPHT segments
  std::vector<int> chosen;          // the ones fitted
  double agreement = 0;             // of the chosen ones, length-weighted
};
HoughPick pick_horizon_segments(const cv::Mat& edges, const cv::Mat& sky_mask, const HoughParams& params);

}  // namespace horizon::hsv
