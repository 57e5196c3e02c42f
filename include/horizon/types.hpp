// Small value types shared by every part of Horizon.
//
// Conventions (README "Conventions"):
//   image  x right, y down, origin at the centre of the top-left pixel, units = pixels;
//   body   FRD (x forward, y right, z down); world NED; R_wb = Rz(yaw)·Ry(pitch)·Rx(roll);
//   camera x right, y down, z forward (= body x unless a calibration says otherwise);
//   roll > 0 right wing down, pitch > 0 nose up; degrees at interfaces, radians inside.
#pragma once

#include "horizon/angles.hpp"
#include "horizon/error.hpp"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace horizon {

// A line a·x + b·y + c = 0 in image pixels, normalised so that a² + b² = 1 and oriented so
// that a·x + b·y + c > 0 on the sky side. (a, b) is then the unit normal pointing into the sky.
struct Line {
  double a = 0.0, b = 1.0, c = 0.0;

  static Line through(cv::Point2d p, cv::Point2d q);                  // orientation arbitrary
  static Line from_angle_point(double angle_rad, cv::Point2d point);  // direction angle in image
  double signed_distance(cv::Point2d p) const { return a * p.x + b * p.y + c; }
  Line flipped() const { return {-a, -b, -c}; }
  // Orient so that `sky_point` lies on the positive side.
  Line oriented_toward(cv::Point2d sky_point) const;
  // Direction angle of the line in the image, in (-90, 90] degrees, measured from +x toward +y.
  double angle_deg() const;
  // The same line after the axis-aligned map x' = sx·x + tx, y' = sy·y + ty (sx, sy > 0),
  // e.g. from processing pixels to input pixels.
  Line mapped(double sx, double tx, double sy, double ty) const;
  bool valid() const;
};

// Where a line crosses the border of a width × height image (pixel-centre coordinates, so the
// border is x ∈ [0, width−1], y ∈ [0, height−1]). Returns false when it misses the image.
bool clip_to_image(const Line& line, cv::Size size, cv::Point2d& p1, cv::Point2d& p2);

// What the sensor sees, which decides the sky's side of the horizon. A clear or overcast sky is
// colder than the ground and the sea, so a thermal camera sees it as the darker side; a visible
// camera sees a daylight sky as the brighter side. A grey frame alone cannot tell the two: a warm
// field beside a cool one seen from above is, on one frame, a bright sky over dark ground. The
// camera file says which it is (key `spectral_band`, camera.hpp), and the detector then reads
// the sky's side per frame only among the readings the band allows (DetectorOptions::band).
enum class SpectralBand : uint8_t {
  kUnknown,  // not said: either reading, told per frame (SkyPolarity::kAuto)
  kVisible,  // daylight, colour or monochrome: the sky is the brighter side
  kThermal,  // thermal infrared (LWIR 8-14 µm, MWIR 3-5 µm), white-hot: the sky is the darker side
};
const char* spectral_band_name(SpectralBand band);  // "unknown", "visible", "thermal"

// The measurements behind a line, from which its confidence is computed. Factors are in
// [0, 1], 1 the strongest; a detector that does not measure a factor leaves it at 1.
struct LineEvidence {
  double sky_score = 1;        // cascade score (3) of the sky component
  double support = 1;          // share of the sky boundary within a few pixels of the line
  double smoothness = 1;       // 1 when the sky side is far smoother than the ground side
  double sharpness = 1;        // 1 for a sharp sky-ground transition across the line, 0 for none
  double sky_fraction = 0.5;   // share of the active area on the sky side of the line
  double residual = 0;         // median distance of the boundary to the line / image height
  double span = 1;             // extent of the boundary along the line / the line's chord
  bool thin_sky = false;       // the sky was found by the cascade's thin-sky pass
  bool sky_darker = false;     // the sky was taken as the darker side (Detection::sky_darker)
  bool against_prior = false;  // the line disagrees with the prior it was given
  bool haze_placed = false;    // placed by the haze's shape (GHLD: refine/haze_horizon.hpp)
};

// What a detector returns for one frame. It knows nothing of cameras or time.
//
// has_horizon = true only when the detector stands behind the line: its confidence reaches the
// detector's min_confidence. A line under it is kept as a candidate: has_horizon = false,
// candidate = true, reason_code = kLowConfidence, and `line`, `confidence`, `evidence` and the
// diagnostics describe it; so is a line the detector refuses for another reason, given in
// reason_code (kInvertedInHaze). Without any line, candidate = false and `line` is meaningless.
struct Detection {
  bool has_horizon = false;
  bool candidate = false;              // a line was found but is not stood behind (reason_code)
  Line line;                           // input pixels, sky on the positive side
  double confidence = 0.0;             // in [0, 1]; see the detector's documentation for its meaning
  Reason reason_code = Reason::kNone;  // why there is no horizon (kNone when has_horizon)
  std::string reason;                  // the same for a person, with the figures behind it
  LineEvidence evidence;               // what the confidence was computed from

  // Diagnostics for overlays, evaluation and the paper's attitude model.
  cv::Rect active_area_px;               // the part of the frame inside constant bars (empty: all of it)
  cv::Mat sky_mask;                      // CV_8U, 255 = sky, over the active area, processing resolution
  double mask_scale = 1.0;               // input pixels per sky_mask pixel
  std::vector<cv::Point2d> boundary_px;  // sky-ground boundary, raw (distorted) input pixels
  std::vector<cv::Vec4f> segments_px;    // line segments that voted for the line (input px)
  double sky_score = 0.0;                // cascade score (3) of the chosen component
  bool sky_darker = false;               // the sky was taken as the darker side (SkyPolarity)
  cv::Point2d sky_centroid_px{0, 0};     // centroid of the sky component, input pixels
};

}  // namespace horizon
