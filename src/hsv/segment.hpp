// HSV dynamic-threshold sky segmentation (Section 2.2 of seed 001).
//
// A pixel is sky when H ∈ [h_min, h_max] and S ∈ [s_min, s_max] (H and S scaled to [0, 1]) and
// V ≥ T(x), a local threshold. The paper's V rule, written down exactly as we implement it:
//   base       med(x)  = median of V over the w × w window around x (w = 15);
//   variation  σ(x)    = standard deviation of V over the same window;
//   threshold  T(x)    = med(x) − m_max · (1 − min(1, σ(x)/σ_ref)).
// Where the window varies (σ ≥ σ_ref, e.g. across the horizon) the threshold is the local
// median itself: the most sensitive split between the bright and the dark half. Where the window
// is uniform (σ → 0) the threshold drops m_max below the median: insensitive, the whole uniform
// region passes (a uniform ground is rejected by H and S, not by V). T is then smoothed with a
// bilateral filter (so neighbouring windows join without seams) and floored at v_min. The mask
// is closed morphologically (holes, noise, ragged edges).
#pragma once

#include "horizon/hsv.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace horizon::hsv {

struct HsvWorkspace {
  cv::Mat hsv, ch[3], med, mean, sq, thr, thr_s, mask, pale, labels;
  std::vector<uint8_t> median_padded;  // the median filter's bordered copy of V
};

// `bgr8` at the processing resolution; returns the sky mask (CV_8U, 255 = sky).
cv::Mat segment_hsv(const cv::Mat& bgr8, const HsvSegmentParams& params, HsvWorkspace& ws);
cv::Mat segment_hsv(const cv::Mat& bgr8, const HsvSegmentParams& params = {});

}  // namespace horizon::hsv
