// Errors and the one convention for "no result": a result carries `has_<thing>` (or, inside a
// stage, `found`), and when that is false a `Reason` code beside a sentence for a person.
// Header-only apart from reason_name; no OpenCV.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace horizon {

// Thrown for invalid parameters and unusable inputs. The message names the input and says what
// was wrong and what was expected (Ceres style). Never thrown for image content: a frame without
// a usable horizon is a result with has_horizon = false and a Reason.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Why a detector, a stage or the heading gave no result. kNone when there is one.
enum class Reason : uint8_t {
  kNone = 0,
  kImageTooSmall,      // under kMinDetectSide pixels on a side
  kNoBorderComponent,  // GHLD III-C: no component touches the image border
  kSizeFilter,         // GHLD III-C: no border component covers Thr_size of the image
  kIntensityFilter,    // GHLD III-C: no large border component brighter than the mean
  kScoreFilter,        // GHLD III-C: no candidate reaches Thr_score
  kNoBoundary,         // the sky component has no boundary inside the image
  kBoundaryTooShort,   // fewer boundary points than a line needs
  kNoLineSegment,      // GHLD III-D: no straight segment along the boundary
  kNoBlueSky,          // HSV 2.2: the colour rule finds (almost) no sky
  kAllSky,             // HSV 2.2: the sky mask covers the whole frame
  kNoStraightEdge,     // HSV 2.3: no PPHT segment along the sky mask
  kLineOutsideImage,   // the fitted line does not cross the image
  kLowConfidence,      // a candidate line under DetectorOptions::min_confidence
  kSunBelowHorizon,    // heading: night, no skylight pattern
  kTooFewPixels,       // heading: too few valid, polarized pixels
  kHeadingUncertain,   // heading: its 1σ exceeds HeadingParams::max_sigma_deg (a sun near the zenith)
  kInvertedInHaze,     // GHLD: the thick-haze pass's line has its sky below it, a side not trusted
  kInvertedGrey,       // GHLD, polarity auto: a grey frame's line has its sky below it, a side not trusted
  kUnevenSky,          // GHLD: a dark sky side varies along the line and does not rise toward it
  kSkyBelowLine,       // GHLD: the line's ground side is mostly sky mask: it splits no sky from ground
  kSkyBeyondLine,      // GHLD: a region like the line's sky lies beyond it: the horizon is not straight
};

// A stable identifier for a Reason ("image_too_small", ...), for logs and machine readers.
const char* reason_name(Reason reason);

}  // namespace horizon
