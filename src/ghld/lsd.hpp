// LSD, the line segment detector of Grompone von Gioi, Jakubowicz, Morel and Randall ("LSD: a
// Line Segment Detector", IPOL 2012), the tool of GHLD's Algorithm 1 step 3 [29] — our own
// implementation, so that step 3 allocates nothing per frame and runs only over the crop it is
// given. The steps and their names follow the paper and its reference code:
//   1. gaussian_sampler: Gaussian anti-aliasing (σ = sigma_scale / scale) and resampling by `scale`
//      (as OpenCV's LSD does it: blur, then bilinear, 8-bit results — see the .cpp);
//   2. ll_angle: the 2×2 gradient, its norm and level-line angle; pixels whose norm is at most
//      ρ = quant / sin(τ) are NOTDEF (their angle is unreliable); pixels are pseudo-ordered by
//      norm into n_bins bins (strongest first, raster order within a bin);
//   3. region_grow: from each unused seed, 8-connected pixels whose level-line angle is within τ of
//      the region's running mean angle;
//   4. region2rect: the rectangle of the region — centre and principal axis of the gradient-norm
//      weighted inertia, length and width from the extreme projections;
//   5. refine (OpenCV's LSD_REFINE_STD, the configuration GHLD used): a rectangle whose density of
//      region points is below density_th is regrown with τ = 2·σ of the angles near the seed, then
//      shrunk (reduce_region_radius) until it is dense enough or too small.
// Regions smaller than −log10(NT)/log10(p) points (p = τ/π, NT = (W·H)^(5/2)·11) cannot be
// meaningful and are skipped. Like LSD_REFINE_STD, no NFA validation (its log_eps is only used by
// the advanced refinement). The one difference from OpenCV's implementation: within a bin the
// pseudo-order is raster order (OpenCV's std::sort leaves ties in an unspecified order), so that
// the output is deterministic; the paper preset's results depend on that tie order a little
// (docs/results.md).
#pragma once

#include "horizon/ghld.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace horizon::ghld {

struct LsdWorkspace {                      // reused across calls
  std::vector<float> tmp, scaled, kernel;  // gaussian_sampler: the two blur passes, result, taps
  std::vector<float> row_in;               // gaussian_sampler: one input row as floats
  std::vector<int> col_x0;                 // gaussian_sampler: per output column, source column
  std::vector<float> col_fx;               //   and its fraction
  std::vector<float> angle, modgrad;       // ll_angle, per scaled pixel (angle NOTDEF = −1024)
  std::vector<uint8_t> used;
  std::vector<uint32_t> bin_count;  // pseudo-ordering (counting sort)
  std::vector<int> ordered;         // pixel indices, strongest norm first
  struct RegionPoint {
    int x, y;
    float angle, modgrad;
  };
  std::vector<RegionPoint> region;
};

// Segments (x1, y1, x2, y2) in the pixel coordinates of `gray8` (CV_8UC1), appended to `lines`
// after clearing it.
void lsd_detect(const cv::Mat& gray8, const LsdParams& params, LsdWorkspace& ws, std::vector<cv::Vec4f>& lines);

}  // namespace horizon::ghld
