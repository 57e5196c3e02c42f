// GHLD stage 2: connected-domain cascade filtering (Section III-C of seed 000).
//
// Per component: size, centroid, mean intensity, bounding box and the number of its pixels on
// the image border. The score (3) is
//     Score_n = (Size_n / max_S + Intensity_n / max_I + B_num_n / max_B) / 3,
// the maxima taken over all components of the frame. Filters, in the paper's order:
//   boundary (B_num > 0) → size (≥ size_fraction · image) → intensity (> the image's mean)
//   → score (≥ Thr_score); the highest score among the survivors is the sky component.
// No survivor means no horizon in this frame, unless the second pass at a smaller Thr_size
// (CascadeParams::thin_sky_fraction) finds one.
#pragma once

#include "horizon/ghld.hpp"

#include "ghld/segment.hpp"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace horizon::ghld {

struct ComponentStats {
  int label = -1;
  int size = 0;                // pixels
  cv::Point2d centroid{0, 0};  // processing pixels
  double mean_intensity = 0;   // grey levels
  cv::Rect bbox;
  int border_pixels = 0;  // pixels on the image border (B_num)
  double score = 0;       // eq. (3)
};

struct CascadeResult {
  bool found = false;
  ComponentStats sky;
  Reason reason_code = Reason::kNone;  // which filter removed the last candidate
  std::string reason;
  std::vector<ComponentStats> components;  // all of them, for diagnostics
  double image_mean = 0;
  bool thin_sky = false;  // found by the second pass at CascadeParams::thin_sky_fraction
};

// Per-component accumulators and candidate lists, reused across frames.
struct CascadeWorkspace {
  struct Acc {
    long long size = 0, sx = 0, sy = 0, si = 0, border = 0;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  std::vector<Acc> acc;
  std::vector<const ComponentStats*> cand, next;
  std::string first_reason;  // the first pass's reason while the thin-sky pass runs
};

// Fills `out` (its vectors keep their capacity: at a steady frame size nothing is allocated).
void cascade_filter(const Segmentation& seg, const cv::Mat& gray8, const CascadeParams& params, CascadeWorkspace& ws,
                    CascadeResult& out);
CascadeResult cascade_filter(const Segmentation& seg, const cv::Mat& gray8, const CascadeParams& params);

// Beyond the paper (GhldParams::sky_polarity = kAuto): given the cascade's candidate on the grey
// image (`bright`) and on its negative (`dark`), whether the dark one is the sky. The sky lies
// above the ground in a camera that is not upside down. A colour frame comes from a visible-light
// camera, whose sky is bright by day, so there the dark candidate must also be the smoother of the
// two (the lower mean absolute 4-neighbour Laplacian, which a smooth gradient does not raise). A
// grey frame may come from a thermal camera, whose sky is dark: there the dark candidate is taken
// when it lies above.
bool dark_candidate_is_sky(const Segmentation& seg, const cv::Mat& gray8, const ComponentStats& bright,
                           const ComponentStats& dark, bool grey_frame);

// Whether an 8-bit BGR frame has (almost) no colour: a thermal or monochrome camera.
bool is_grey_frame(const cv::Mat& bgr8);

}  // namespace horizon::ghld
