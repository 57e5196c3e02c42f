// Retinex + dark-channel dehazing (Section 2.1 of seed 001), a front end for any method: the
// HSV method's DehazedDetector (horizon/hsv.hpp) and GHLD's dehazed pass (GhldParams::auto_dehaze).
//
//   I = R·L (Retinex), in the log domain log R = log I − log L, with the illumination
//       L = G_σ * I (a Gaussian of the input, per channel);
//   dark(L)(x) = min over the patch Ω(x) of min over c of L_c (He, Sun, Tang, CVPR 2009);
//   A = per-channel mean of L over the brightest `top_fraction` (0.1 %) of dark(L);
//   t = 1 − ω·dark(L/A), ω = 0.95;   L' = (L − A) / max(t, t0) + A, t0 = 0.1;
//   R' = histogram-equalised R;      output = R'·L'.
// Choices where the paper is silent:
//   - σ = 3 % of the image's longer side, and the patch 3 % too;
//   - L, the dark channel, A, t and L' are computed at a quarter of the resolution and L'/L is
//     upsampled: illumination is smooth by construction, so nothing finer is lost there and no
//     guided refinement is needed;
//   - the haze-free reference: the dark channel of a haze-free scene is not 0 once L is a
//     Gaussian (blurring lifts the minimum), so the darkest `clear_percentile` (1 %) of dark(L/A)
//     is taken as the haze-free level d0 (the nearest scene point, t ≈ 1) and
//     t = 1 − ω·max(0, dark(L/A) − d0)/(1 − d0). A clear frame then keeps t ≈ 1 instead of having
//     its ground darkened (set clear_percentile = 0 for the paper's t);
//   - R is equalised on its luminance (the grey ratio Y(I)/Y(L) mapped from [0, 2] to 8 bits),
//     and the colour ratios are kept, so hues do not shift; the equalised ratio is blended with
//     the original by `reflectance_gain` (1 = the paper's full equalisation). By default (< 0) the
//     weight follows the haze: w = clamp((0.8 − t_g)/0.4, 0, 1), t_g = the median transmission
//     over the pixels darker than the atmosphere (dark(L) < 0.85·min A), so a clear frame is left
//     nearly unchanged and a hazy one gets the paper's full enhancement (a frame with almost no
//     such pixels, < 5 %, is all haze: w = 1); and a dark frame is enhanced too:
//     w = max(w, clamp((0.35 − Ȳ)/0.15, 0, 1)), Ȳ = the mean luminance in [0, 1] (low light).
#pragma once

#include "horizon/hsv.hpp"
#include "image/filters.hpp"
#include "image/processing.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace horizon::hsv {

struct DehazeWorkspace {
  // At the working resolution:
  cv::Mat L;            // the illumination G_σ * I, CV_32FC3 in [1/255, 1]
  cv::Mat dark;         // dark(L), CV_32FC1
  cv::Mat t;            // the transmission, CV_32FC1
  cv::Mat gain_small;   // L'/L per channel, CV_32FC3
  cv::Mat y_L_small;    // the luminance of L, CV_32FC1
  cv::Mat channel_min;  // the minimum over the channels, before the patch's
  // At the input's resolution:
  cv::Mat gain, y_L;          // the two above, upsampled
  cv::Mat y_ratio;            // the reflectance's luminance Y(I)/Y(L), CV_32FC1
  cv::Mat y8;                 // that ratio in 8 bits, histogram-equalised
  cv::Mat out;                // the dehazed frame, CV_8UC3
  std::vector<float> values;  // a copy of one map for its order statistics
  DownscaleScratch area;
  FilterScratch filter;
};

// dehaze() of horizon/hsv.hpp with the caller's buffers, reused across frames: at a steady frame
// size it allocates nothing. The result is ws.out: the next call overwrites it (OpenCV's output
// convention), so a caller that keeps a frame clones it.
cv::Mat dehaze(const cv::Mat& bgr8, const DehazeParams& params, DehazeWorkspace& ws,
               DehazeDiagnostics* diagnostics = nullptr);

}  // namespace horizon::hsv
