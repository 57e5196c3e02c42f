// Horizon detectors: one frame in, one Detection out. A detector knows nothing of cameras or
// time; attitude comes from the shared geometry (attitude.hpp) and time from the tracker.
//
// Thread safety: a Detector keeps per-frame buffers, so one instance serves one thread at a
// time. Separate instances share nothing and may run on separate threads.
#pragma once

#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <string>

namespace horizon {

// DetectorOptions::min_confidence: the preset's own threshold (GhldParams::min_confidence; 0 for HSV).
inline constexpr double kPresetMinConfidence = -1.0;

enum class Method : uint8_t {
  kGhld,  // graph-based horizon line detection (seed 000, Section III)
  kHsv,   // HSV dynamic threshold → adaptive bilateral Canny → PPHT (seed 001, Section 2)
};
enum class Preset : uint8_t {
  kDefault,  // the papers' stages with our refinements (README "Beyond the paper")
  kPaper,    // the parameters as published
};
// Which side of the horizon is the sky. Seed 000's cascade (III-C) keeps a component brighter
// than the frame's mean: daylight in visible light. In thermal infrared the clear sky is cold and
// the ground or sea warm, so the sky is the darker side.
enum class SkyPolarity : uint8_t {
  kAuto,    // decided per frame (GHLD: ghld.hpp, GhldParams::sky_polarity)
  kBright,  // the sky is the brighter side (visible light by day)
  kDark,    // the sky is the darker side (thermal infrared, white-hot)
};

const char* method_name(Method method);               // "ghld", "hsv"
const char* preset_name(Preset preset);               // "default", "paper"
const char* sky_polarity_name(SkyPolarity polarity);  // "auto", "bright", "dark"

struct DetectorOptions {
  Method method = Method::kGhld;
  Preset preset = Preset::kDefault;
  // Frames whose longer side exceeds this are downscaled before detection (the paper works at
  // 480×300 and 240×150). 0 = the preset's own choice; < 0 = full resolution.
  int process_max_side = 0;
  // Run the Retinex + dark-channel front end (seed 001, 2.1) before the method on every frame.
  // GHLD's default preset needs no such switch: a hazy frame takes a dehazed pass by itself
  // (GhldParams::auto_dehaze).
  bool dehaze = false;
  // has_horizon only for a line whose confidence reaches this; a line under it is kept as a
  // candidate (Detection in types.hpp). In [0, 1], 0 keeping every line; < 0 (the default) the
  // preset's own: 0.3 for GHLD's default preset, whose confidence is calibrated
  // (docs/confidence.md), 0 for the paper preset, for HSV and behind the dehazing front end,
  // whose confidences are not.
  double min_confidence = kPresetMinConfidence;
  // Unset: the preset's own (GHLD's default preset kAuto; its paper preset and HSV kBright, as
  // published). HSV's dynamic threshold takes the bright side and accepts only kBright.
  std::optional<SkyPolarity> sky_polarity;
  // What the camera sees (types.hpp SpectralBand; Pipeline passes on its camera file's band when
  // this is kUnknown). Under kAuto the sky's side is then read only as the band allows: a thermal
  // camera's sky is the darker side (a frame with no dark candidate has no horizon), a visible
  // camera's the brighter; the per-frame checks kAuto makes of a grey frame's line stay.
  // kBright and kDark are the caller's own reading and the band does not change them. HSV takes
  // no thermal band.
  SpectralBand band = SpectralBand::kUnknown;
  // The frames are a pinhole's, or as good as one (rectified, or a lens of little distortion):
  // their horizon is a straight line, so a region like the sky beyond the line refutes it (GHLD:
  // ghld.hpp, SkyBeyondParams; Reason::kSkyBeyondLine). false for the raw frames of a lens known
  // to distort, where the horizon curves; Pipeline sets it so.
  bool pinhole_frames = true;
  void validate() const;  // throws horizon::Error
};

class Detector {
 public:
  virtual ~Detector() = default;
  // `bgr8`: 8-bit, 3-channel (use to_bgr8 for anything else). Never throws for image content:
  // a frame without a usable horizon gives has_horizon = false and a reason.
  Detection detect(const cv::Mat& bgr8) { return detect(bgr8, nullptr); }
  // With a prior: the line the tracker predicts for this frame (input pixels, sky positive).
  // It supervises the choice of the line (GHLD: the cluster centre, III-E end) and a frame whose
  // line disagrees with it is scored down (confidence halved).
  Detection detect(const cv::Mat& bgr8, const Line* prior) {
    Detection out;
    detect_into(bgr8, prior, out);
    return out;
  }
  // The same into a caller's Detection, reusing its vectors and its sky_mask buffer (OpenCV's
  // output convention: a sky_mask header the caller kept is overwritten by the next frame).
  // GHLD then allocates nothing per frame at a steady frame size, a hazy frame's dehazed pass
  // (GhldParams::auto_dehaze) included.
  void detect_into(const cv::Mat& bgr8, const Line* prior, Detection& out);
  virtual std::string name() const = 0;

  double min_confidence() const { return min_confidence_; }
  void set_min_confidence(double min_confidence);  // in [0, 1]; throws horizon::Error

 protected:
  // The detector's best line with its confidence, before min_confidence is applied; a line the
  // detector itself does not stand behind comes back with has_horizon = false, candidate = true
  // and its reason.
  virtual void detect_line(const cv::Mat& bgr8, const Line* prior, Detection& out) = 0;

 private:
  double min_confidence_ = 0.0;
};

// Throws horizon::Error for options out of range.
std::unique_ptr<Detector> make_detector(const DetectorOptions& options);

namespace refine {

// Beyond the papers: the sky-ground boundary placed on the input frame's own edge (both methods
// end with it in their default presets). Each boundary point moves along the line's normal to
// where the grey profile first leaves the sky level by `departure` of the sky-ground contrast,
// then the line is refitted by total least squares in a shrinking band.
struct EdgeRefineParams {
  bool enabled = false;
  double radius_fraction = 0.10;  // profile half-length R = this × the image's longer side
  double departure = 0.15;        // fraction of the sky-ground contrast that ends the sky
  // A pixel integrates the scene over its footprint, so a sampled profile leaves the sky level
  // about half a pixel before the edge does (for a sharp step the `departure` crossing between
  // bilinear samples lies 0.55 px on the sky side on average over the edge's sub-pixel phase).
  // The crossing is moved this far toward the ground.
  double footprint_offset_px = 0.5;
  double min_contrast = 8.0;    // grey levels; flatter profiles are not used
  double band_fraction = 0.04;  // first fitting band = this × longer side; then 3·robust σ
  double min_band_fraction = 0.015;
  int iterations = 3;
  int max_points = 2000;  // boundary points used (evenly subsampled beyond this)
  // The band fit's line is moved, parallel, to this quantile of the moved points' distances
  // from it, less the edge noise's share (geometry/line_fit.hpp, fit_line_floor), over the
  // points within the first band on the ground side: clutter on the skyline hides sky above the
  // horizon, never below. 0 = the band fit's line.
  double floor_quantile = 0.0;
  // The floor may turn, by at most atan(floor_max_tilt), onto a straight stretch where the
  // horizon shows between the clutter (a clearing, a gap between buildings) and the clutter
  // elsewhere tilts the skyline's general direction. 0 = the floor keeps the band fit's
  // direction. Only with floor_quantile > 0.
  double floor_max_tilt = 0.0;
  // A profile whose sky's level reaches this grey level is clipped: it leaves the sensor's top
  // where sky and glare together fall under it, which near the sun lies below the horizon, on
  // ground the glare lifts. Such points cannot show the horizon below the rest, so the floor is
  // taken without them (and kept parallel, since the stretch's tests read the shape between
  // neighbouring points). > 255: no profile is clipped.
  double clipped_level = 250.0;
  // Clipped points whose median lies on the ground side of the rest's line by more than this
  // many robust σ of the rest's residuals (and 1 px), and by no more than half their stretch
  // along it, are a glare pocket: the band fit is then the rest's, and so is the transition's
  // width. They must be fewer than the rest, or stretch along the line over at most
  // glare_max_span_fraction.
  double glare_pocket_sigmas = 3.0;
  // A sun's glare saturates a disc a few degrees across about the sun, a small part of the
  // view, while an overexposed sky is clipped all along the horizon. So clipped points that
  // outnumber the rest (a thin sky whose sliver the glare fills) can still be a pocket where
  // they stretch along the line over at most this × the image's longer side. 0: a clipped
  // majority is always the exposure's.
  double glare_max_span_fraction = 1.0 / 3.0;
  // Confidence factor from the transition width w: 1 − w/(width_tolerance × image height),
  // clamped to [0, 1]. The usual pass tolerance is 5 % of the height and the line lies within
  // the transition, so a transition twice that wide leaves the pass a coin toss.
  double width_tolerance = 0.10;
  void validate() const;  // throws horizon::Error
};

// Beyond the papers: the horizon inside aerial haze, from the shape of the haze (Koschmieder's
// law along the line's normal; src/refine/haze_horizon.hpp). Applied where the edge's transition
// is wider than a few pixels.
struct HazeHorizonParams {
  bool enabled = false;
  double sky_fraction = 0.10;         // profile length into the sky, × the image height
  double ground_fraction = 0.35;      // and into the ground
  double max_shift_fraction = 0.12;   // the horizon is searched this far (× height) toward the sky
  double min_kappa_px = 4.0;          // thinner haze: the edge is the horizon
  double min_r2 = 0.97;               // the model must explain the profile this well
  double knee_reach_fraction = 0.20;  // a moved line's knee is then searched this far (× height) up
  double max_turn_deg = 8.0;          // with the line turned up to this far; knee_reach 0: no search
  double knee_band_kappa = 1.0;       // and read to κ·this below the line: ground contrast ≤ e^−1
  double max_kappa_fraction = 0.6;    // κ is searched up to this × the profile's ground run
  // Thick haze (the dehazed pass): the line is first moved up to the air-light's ridge.
  double ridge_reach_fraction = 0.5;      // the ridge is sought this far (× height) up; 0: no ridge
  double ridge_drop = 2.0;                // grey levels the mean profile must fall beyond the ridge
  double ridge_spread_ratio = 3.0;        // the climbed band's spread along the line ≤ this × the sky's
  double ridge_max_kappa_fraction = 1.2;  // max_kappa_fraction once on the ridge: κ = β·h·f is large
  // Clutter, not haze: a placed line is kept only while the share of pixels as bright as the sky
  // under it (where the profile has left the sky's level) stays under this; sky never shows
  // below the horizon, but does between blocks or crowns on the ground. 0: no test.
  double max_sky_below = 0.1;
  // The air-light's ridge, not above it: in daylight the horizon is the brightest level along the
  // normal, so where the mean profile under a placed line rises more than this (grey levels), the
  // line is moved down to the ridge's top (a sea in clear air mirrors the sky ever more brightly
  // toward the horizon, which the haze's shape fits from too high up). 0: no test.
  double max_rise_below = 3.0;
  // The knee search turns the line to where the haze's shape fits across every column, which
  // holds where the air-light is even along the horizon. A sun's glare lifts the ground near the
  // sun and fades along the line, and the turn would follow it: where the edge refinement left a
  // glare pocket out (EdgeRefineParams::glare_pocket_sigmas) on the frame's own levels, the line
  // is only moved, not turned. false: the knee is searched there too.
  bool glare_stops_knee = true;
  void validate() const;  // throws horizon::Error
};

}  // namespace refine
}  // namespace horizon
