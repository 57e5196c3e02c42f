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
  // A rival sky (only with thin_sky_fraction > 0): the brightest border component, at least
  // thin_sky_fraction of the image and brighter than the image mean, that is brighter than the
  // sky the cascade chose, scored by (3) among the components of that size and passing
  // Thr_score. The chosen sky won on size; when the true sky is a sliver behind a bright field, it
  // is this one, and the detector keeps the line it stands behind more firmly. `rival` is that
  // component whether or not it passes Thr_score (label −1: none, reset on every frame); the
  // cold side tries it, where its first line would not be reported, without the score
  // (GhldParams::cold_rival_sky).
  bool rival_found = false;
  ComponentStats rival;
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

// Beyond the paper (GhldParams::sky_polarity = kAuto): whether an 8-bit BGR frame has (almost)
// no colour, as a thermal or monochrome camera gives, perhaps under an overlay drawn in colour
// (under a tenth of the frame has colour). A colour camera sees daylight, whose sky is the bright
// side; a grey frame's sky may be the dark side.
bool is_grey_frame(const cv::Mat& bgr8);

}  // namespace horizon::ghld
