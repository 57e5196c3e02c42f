#include "horizon/error.hpp"

namespace horizon {

const char* reason_name(Reason r) {
  switch (r) {
    case Reason::kNone: return "none";
    case Reason::kImageTooSmall: return "image_too_small";
    case Reason::kNoBorderComponent: return "no_border_component";
    case Reason::kSizeFilter: return "size_filter";
    case Reason::kIntensityFilter: return "intensity_filter";
    case Reason::kScoreFilter: return "score_filter";
    case Reason::kNoBoundary: return "no_boundary";
    case Reason::kBoundaryTooShort: return "boundary_too_short";
    case Reason::kNoLineSegment: return "no_line_segment";
    case Reason::kNoBlueSky: return "no_blue_sky";
    case Reason::kAllSky: return "all_sky";
    case Reason::kNoStraightEdge: return "no_straight_edge";
    case Reason::kLineOutsideImage: return "line_outside_image";
    case Reason::kLowConfidence: return "low_confidence";
    case Reason::kSunBelowHorizon: return "sun_below_horizon";
    case Reason::kTooFewPixels: return "too_few_pixels";
    case Reason::kHeadingUncertain: return "heading_uncertain";
    case Reason::kInvertedInHaze: return "inverted_in_haze";
    case Reason::kInvertedGrey: return "inverted_grey";
    case Reason::kUnevenSky: return "uneven_sky";
    case Reason::kSkyBelowLine: return "sky_below_line";
    case Reason::kSkyBeyondLine: return "sky_beyond_line";
  }
  return "unknown";
}

}  // namespace horizon
