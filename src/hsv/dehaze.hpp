// Retinex + dark-channel dehazing (Section 2.1 of seed 001), a front end for any method.
//
//   I = R·L (Retinex), in the log domain log R = log I − log L, with the illumination
//       L = G_σ * I (a Gaussian of the input, per channel);
//   dark(L)(x) = min over the patch Ω(x) of min over c of L_c (He, Sun, Tang, CVPR 2009);
//   A = per-channel mean of L over the brightest `top_fraction` (0.1 %) of dark(L);
//   t = 1 − ω·dark(L/A), ω = 0.95;   L' = (L − A) / max(t, t0) + A, t0 = 0.1;
//   R' = histogram-equalised R;      output = R'·L'.
// Choices where the paper is silent (documented here and in the README):
//   - σ = 3 % of the image's longer side (14 px at 480), patch = 3 % too (15 px at 480);
//   - L, the dark channel, A, t and L' are computed at a quarter of the resolution and L'/L is
//     upsampled: illumination is smooth by construction, and this keeps the front end within
//     ≤ 3 ms at 480×300 (no guided refinement is needed at that smoothness);
//   - the haze-free reference: the dark channel of a haze-free scene is not 0 once L is a
//     Gaussian (blurring lifts the minimum), so the darkest `clear_percentile` (1 %) of dark(L/A)
//     is taken as the haze-free level d0 (the nearest scene point, t ≈ 1) and
//     t = 1 − ω·max(0, dark(L/A) − d0)/(1 − d0). A clear frame then keeps t ≈ 1; without this
//     the ground of a clear frame is darkened by a third (set clear_percentile = 0 for the paper's t);
//   - R is equalised on its luminance (the grey ratio Y(I)/Y(L) mapped from [0, 2] to 8 bits),
//     and the colour ratios are kept, so hues do not shift; the equalised ratio is blended with
//     the original by `reflectance_gain` (1 = the paper's full equalisation). By default (< 0) the
//     weight follows the haze: w = clamp((0.8 − t_g)/0.4, 0, 1), t_g = the median transmission
//     over the pixels darker than the atmosphere (dark(L) < 0.85·min A), so a clear frame is left
//     nearly unchanged and a hazy one gets the paper's full enhancement (a frame with almost no
//     such pixels, < 5 %, is all haze: w = 1); and a dark frame is enhanced too:
//     w = max(w, clamp((0.35 − Ȳ)/0.15, 0, 1)), Ȳ = the mean luminance in [0, 1] (low light).
#pragma once

#include <opencv2/core.hpp>

namespace horizon::hsv {

struct DehazeParams {
  double sigma_fraction = 0.03;   // 2.1: Gaussian σ of the illumination, × longer image side
  double patch_fraction = 0.03;   // 2.1 / He et al.: dark-channel patch Ω, × longer image side
  double top_fraction = 0.001;    // 2.1: brightest 0.1 % of the dark channel give A
  double omega = 0.95;            // 2.1: ω, haze kept for depth perception
  double t0 = 0.1;                // 2.1: lower bound of the transmission
  double clear_percentile = 0.01; // our haze-free reference d0 (see above); 0 = d0 = 0, the paper's t
  double reflectance_gain = -1.0; // 2.1: weight of the histogram-equalised R (1 = paper, < 0 = by haze)
  int work_divisor = 4;           // L, dark channel and t at 1/work_divisor resolution
  void validate() const;
};

struct DehazeWorkspace {
  cv::Mat f, small, L, dark, t, Lp, gain_small, gain, y_ratio, y8;
};

struct DehazeDiagnostics {
  cv::Vec3d atmospheric_light{0, 0, 0};  // A, in [0, 1] per channel (BGR)
  double mean_transmission = 1.0;
  double reflectance_weight = 1.0;  // the weight actually used
};

// BGR 8-bit in, BGR 8-bit out.
cv::Mat dehaze(const cv::Mat& bgr8, const DehazeParams& params, DehazeWorkspace& ws,
               DehazeDiagnostics* diagnostics = nullptr);
cv::Mat dehaze(const cv::Mat& bgr8, const DehazeParams& params = {});

// No-reference image-quality figures (2.1, Table 2 reports entropy, NRPBM and PBM; we found no
// definition of the latter two we could cite, so we report these instead, named as they are):
struct ImageQuality {
  double entropy_bits = 0;       // Shannon entropy of the 256-bin grey histogram
  double rms_contrast = 0;       // standard deviation of the grey image / 255
  double average_gradient = 0;   // mean of sqrt((gx² + gy²) / 2) of the grey image (grey levels)
};
ImageQuality image_quality(const cv::Mat& bgr8);

}  // namespace horizon::hsv
