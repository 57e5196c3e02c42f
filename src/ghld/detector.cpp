// The GHLD detector: a short driver over the stages (segment → cascade → sky growing → line →
// edge refinement → confidence), each stage a plain function over its workspace.
#include "horizon/ghld.hpp"

#include "geometry/line_fit.hpp"
#include "ghld/cascade.hpp"
#include "ghld/confidence.hpp"
#include "ghld/line_extract.hpp"
#include "ghld/segment.hpp"
#include "ghld/sky_beyond.hpp"
#include "ghld/sky_grow.hpp"
#include "image/dehaze.hpp"
#include "image/filters.hpp"
#include "image/glyphs.hpp"
#include "image/processing.hpp"
#include "refine/edge_refine.hpp"
#include "refine/haze_horizon.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>

namespace horizon::ghld {

namespace {
double sky_ramp(const cv::Mat& g, const Line& line);
double sky_unevenness(const cv::Mat& g, const cv::Mat& mask, double mask_scale, const Line& line);

// Transitions wider than this fraction of the height are looked at for haze
// (refine/haze_horizon.hpp): 15 px at 480 × 300; sharper edges are left as they are.
constexpr double kHazeTransitionFraction = 0.05;

// Everything but the buffers back to "no horizon".
void reset_detection(Detection& det) {
  det.has_horizon = false;
  det.candidate = false;
  det.line = Line{};
  det.confidence = 0.0;
  det.evidence = LineEvidence{};
  det.reason_code = Reason::kNone;
  det.reason.clear();
  det.mask_scale = 1.0;
  det.boundary_px.clear();
  det.segments_px.clear();
  det.sky_score = 0.0;
  det.sky_centroid_px = {0, 0};
  det.sky_darker = false;
}

// ExposureParams: the grey image scaled up when it is dark (the histogram's percentile).
void normalise_exposure(cv::Mat& gray, const ExposureParams& p) {
  if (p.dark_level <= 0 || gray.empty()) return;
  int hist[256] = {0};
  for (int y = 0; y < gray.rows; y += 2) add_histogram_u8(gray.ptr<uint8_t>(y), (gray.cols + 1) / 2, 2, hist);
  int64_t n = 0;
  for (int v : hist) n += v;
  const double want = p.percentile * double(n);
  int level = 255;
  int64_t acc = 0;
  for (int v = 0; v < 256; ++v)
    if ((acc += hist[v]) >= want) {
      level = v;
      break;
    }
  if (level >= p.dark_level) return;
  gray.convertTo(gray, -1, std::min(p.max_gain, p.target / std::max(level, 1)));  // saturating
}

// Whether a line (sky on its positive side) has its sky above it in the image: upright.
bool sky_above(const Line& l) { return l.b < 0; }

void no_horizon(Detection& det, Reason code, const std::string& why) {
  det.reason_code = code;
  det.reason = why;
}

// A line the detector found but does not stand behind, for `code`: the candidate.
void refuse(Detection& det, Reason code, const std::string& why) {
  det.has_horizon = false;
  det.candidate = true;
  no_horizon(det, code, why);
}

// The cascade's rival (CascadeResult::rival) stands as its sky, marked thin by its own size, for
// as long as this lives; the chosen sky and its thin_sky flag come back when it ends.
class RivalAsSky {
 public:
  RivalAsSky(CascadeResult& cascade, double size_fraction, double pixels)
      : cascade_(cascade), was_thin_(cascade.thin_sky) {
    std::swap(cascade_.sky, cascade_.rival);
    cascade_.thin_sky = cascade_.sky.size < size_fraction * pixels;
  }
  ~RivalAsSky() {
    std::swap(cascade_.sky, cascade_.rival);
    cascade_.thin_sky = was_thin_;
  }
  RivalAsSky(const RivalAsSky&) = delete;
  RivalAsSky& operator=(const RivalAsSky&) = delete;

 private:
  CascadeResult& cascade_;
  bool was_thin_;
};

}  // namespace

GhldParams GhldParams::paper() { return GhldParams{}; }

GhldParams GhldParams::tuned() {
  GhldParams p;
  p.line.refine_iterations = 3;           // beyond the paper: TLS on the boundary (line_extract.hpp)
  p.cascade.score_over_survivors = true;  // beyond the paper: see cascade.hpp
  p.grow.enabled = true;                  // beyond the paper: see sky_grow.hpp
  p.edges.enabled = true;                 // beyond the paper: see edge_refine.hpp
  p.edges.floor_quantile = 0.1;           // beyond the paper: the skyline's floor
  p.edges.floor_max_tilt = 0.1;           // and the straight stretch it runs along (5.7°)
  p.haze.enabled = true;                  // beyond the paper: see refine/haze_horizon.hpp
  p.auto_dehaze = true;                   // beyond the paper: see GhldParams::auto_dehaze
  p.cascade.thin_sky_fraction = 0.02;     // beyond the paper: see CascadeParams
  p.line.second_part_fraction = 0.5;      // beyond the paper: a sky band's other side (LineParams)
  // Beyond the paper: the calibrated confidence (ConfidenceParams), fitted by
  // scripts/calibrate_confidence.py; the features' order is that of the comment there.
  p.confidence.calibrated = true;
  p.min_confidence = 0.3;  // docs/confidence.md: no passing dev line lost, no-horizon views abstained
  p.confidence.bias = -2.8635;
  p.confidence.weights = {-0.0123, 1.5467, 0.0116, 1.9112, 0.4108, -1.5563, 0.5027, 0.0000, 0.0000, -0.6931};
  p.confidence.dark =
      ConfidenceModel{-6.0938, {1.0410, 1.9611, -0.2097, 0.9563, 0.4020, -1.5563, 5.4763, 0.0000, 0.0000, -0.6931}};
  p.confidence.haze =
      ConfidenceModel{4.9598, {-0.1183, 3.2758, 0.9152, 0.0785, 0.8263, 0.1457, 1.1619, 0.0000, 0.0000, -0.6931}};
  // Coarse to fine: segment at 160 px and place the line on the input frame's own edges. The
  // segmentation only has to find the sky component; the line's accuracy comes from the edge
  // refinement at input resolution (docs/results.md compares the processing sizes).
  p.process_max_side = 160;
  p.sky_polarity = SkyPolarity::kAuto;  // beyond the paper: see GhldParams::sky_polarity
  p.exposure.dark_level = 100;          // beyond the paper: see ExposureParams
  p.even_sky_ramp = 0.2;                // beyond the paper: see GhldParams::even_sky_ramp
  p.max_sky_unevenness = 0.01;          // beyond the paper: see GhldParams::max_sky_unevenness
  p.warm_band_max_angle_deg = 10;       // beyond the paper: see GhldParams::warm_band_max_angle_deg
  p.cold_rival_sky = true;              // beyond the paper: see GhldParams::cold_rival_sky
  p.cool_field_share = 0.25;            // beyond the paper: see GhldParams::cool_field_share
  p.min_ground_share = 0.4;             // beyond the paper: see GhldParams::min_ground_share
  p.glyphs.enabled = true;              // beyond the paper: see GlyphParams
  p.sky_beyond.enabled = true;          // beyond the paper: see SkyBeyondParams
  return p;
}

void GlyphParams::validate() const {
  if (!(window_fraction > 0 && window_fraction <= 0.1)) throw Error("GHLD glyphs: window_fraction must be in (0, 0.1]");
  if (!(min_contrast >= 1 && min_contrast <= 255)) throw Error("GHLD glyphs: min_contrast must be in [1, 255]");
  if (!(firm_confidence >= 0 && firm_confidence <= 1)) throw Error("GHLD glyphs: firm_confidence must be in [0, 1]");
}

void ExposureParams::validate() const {
  if (!(dark_level >= 0 && dark_level <= 255)) throw Error("GHLD exposure: dark_level must be in [0, 255]");
  if (!(target > 0 && target <= 255)) throw Error("GHLD exposure: target must be in (0, 255]");
  if (!(percentile > 0 && percentile <= 1)) throw Error("GHLD exposure: percentile must be in (0, 1]");
  if (!(max_gain >= 1 && max_gain <= 64)) throw Error("GHLD exposure: max_gain must be in [1, 64]");
}

void GhldParams::validate() const {
  exposure.validate();
  glyphs.validate();
  sky_beyond.validate();
  segment.validate();
  cascade.validate();
  grow.validate();
  edges.validate();
  haze.validate();
  line.validate();
  confidence.validate();
  if (sky_polarity != SkyPolarity::kAuto && sky_polarity != SkyPolarity::kBright && sky_polarity != SkyPolarity::kDark)
    throw Error("GHLD parameters: unknown sky_polarity code " + std::to_string(int(sky_polarity)));
  if (!(min_confidence >= 0 && min_confidence <= 1)) throw Error("GHLD parameters: min_confidence must be in [0, 1]");
  if (!(even_sky_ramp >= 0 && even_sky_ramp <= 1)) throw Error("GHLD parameters: even_sky_ramp must be in [0, 1]");
  if (!(max_sky_unevenness >= 0 && max_sky_unevenness <= 1))
    throw Error("GHLD parameters: max_sky_unevenness must be in [0, 1]");
  if (!(cool_field_share >= 0 && cool_field_share < 1))
    throw Error("GHLD parameters: cool_field_share must be in [0, 1)");
  if (!(warm_band_max_angle_deg >= 0 && warm_band_max_angle_deg < 90))
    throw Error("GHLD parameters: warm_band_max_angle_deg must be in [0, 90)");
  if (!(min_ground_share >= 0 && min_ground_share < 1))
    throw Error("GHLD parameters: min_ground_share must be in [0, 1)");
  if (process_max_side < 0) throw Error("GHLD parameters: process_max_side must be >= 0 (0 = full resolution)");
}

// Every stage's buffers and results, kept across frames.
struct GhldDetector::Impl {
  GhldParams params;
  SegmentWorkspace seg_ws;
  CascadeWorkspace cascade_ws;
  SkyGrowWorkspace grow_ws;
  LineWorkspace line_ws;
  refine::EdgeRefineWorkspace edge_ws;
  Segmentation seg;
  CascadeResult cascade;
  CascadeWorkspace cascade_ws_dark;  // the darker side's candidate (SkyPolarity::kAuto)
  CascadeResult cascade_dark;
  cv::Mat negative;  // the processing image's negative: the sky taken as the darker side
  LineResult line;
  refine::EdgeRefineResult edge;
  refine::HazeHorizonWorkspace haze_ws;
  cv::Mat gray, small;
  DownscaleScratch resize_scratch;
  GlyphWorkspace glyph_ws;
  cv::Mat unglyphed;               // the processing image with its glyphs filled in (GlyphParams)
  int glyph_strokes = 0;           // the input pass's glyph pixels (find_glyphs)
  bool fill_glyphs_now = false;    // the passes run on the image with its glyphs filled in
  double report_confidence = 0.0;  // lines are reported at this in the running detect()
  Detection as_is_det;             // the line of the frame as it is, glyphs and all
  void detect_passes(const cv::Mat& bgr8, const Line* prior, Detection& det);
  const cv::Mat& without_glyphs(const cv::Mat& work);
  std::vector<cv::Point2d> boundary_in;
  bool dehazed_pass = false;  // the pass runs on the dehazed frame (GhldParams::auto_dehaze)
  // A line of the first pass had a glare pocket left out (refine::EdgeRefineResult::glare_pocket).
  bool glare_in_frame = false;
  // The haze's verdict on the pass's line; a rival line saves it and gives it back when it loses.
  struct PassHaze {
    bool hazy = false;    // the line had a wide transition under a bright sky
    bool placed = false;  // and the haze's shape placed it
    double sigma_px = 0;  // the 1σ of that place
  } haze;
  cv::Mat haze_gray;   // the grey image the haze fit reads: the input's, never the dehazed
  cv::Mat gray_input;  // the input's grey image while the dehazed pass runs
  hsv::DehazeWorkspace dehaze_ws;
  Detection dehazed_det;  // the dehazed pass's result
  Detection rival_det;    // the rival sky's (CascadeResult::rival)
  Detection other_det;    // the line on the sky band's other side (LineParams::second_part_fraction)
  // A Detection without a sky has no mask; its buffer is kept here for the next mask, so that the
  // passes' Detections, swapped as lines win, allocate none at a steady size.
  cv::Mat spare_mask;
  void release_mask(Detection& det) {
    if (det.sky_mask.empty()) return;
    std::swap(det.sky_mask, spare_mask);
    det.sky_mask.release();
  }

  void detect(const cv::Mat& bgr8, const Line* prior, double report_at, Detection& det);
  void run_pass(const cv::Mat& bgr8, const Line* prior, Detection& det);
  void dehazed_pass_if_hazy(const cv::Mat& bgr8, const Line* prior, Detection& det);
  void line_from_sky(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale, const Line* prior,
                     Detection& det, BoundaryPart part = BoundaryPart::kLargest);
  void try_other_side(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale, const Line* prior,
                      Detection& det);
  void try_rival_sky(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale, const Line* prior,
                     Detection& det);
  bool inverted_grey(const cv::Mat& bgr8, const Detection& det) const;
  bool uneven_cold_sky(const Detection& det, double* uneven = nullptr) const;
  bool sky_below_line(const Detection& det, double* ground_share = nullptr) const;
  bool stands(const cv::Mat& bgr8, const Detection& det) const;
  bool prefer(const cv::Mat& bgr8, const Detection& alt, const Detection& det) const;
  void refuse_inverted_grey(const cv::Mat& bgr8, Detection& det) const;
  void refuse_uneven_cold_sky(Detection& det) const;
  void refuse_sky_below_line(Detection& det) const;
  void refuse_sky_beyond_line(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale,
                              Detection& det) const;
  bool cool_field_sky() const;
  void try_colder_sky(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale, const Line* prior,
                      bool field, Detection& det);
  void try_warmer_ground(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale, const Line* prior,
                         Detection& det);
  void line_on_cold_mask(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale, const Line* prior,
                         Detection& alt);
  void try_even_sky(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale, const Line* prior,
                    Detection& det);
  Detection even_det;
  bool find_sky(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale, Detection& det);
  const cv::Mat& choose_polarity(const cv::Mat& bgr8, const cv::Mat& work, Detection& det);
  double place_line(const cv::Mat& bgr8, const ProcessingScale& scale, Detection& det);
  void score_line(const cv::Mat& work, cv::Size input, double sharpness, const Line* prior, Detection& det);
};

GhldDetector::GhldDetector(GhldParams params) : impl_(std::make_unique<Impl>()) {
  params.validate();
  set_min_confidence(params.min_confidence);
  impl_->params = std::move(params);
}
GhldDetector::~GhldDetector() = default;
GhldDetector::GhldDetector(GhldDetector&&) noexcept = default;
GhldDetector& GhldDetector::operator=(GhldDetector&&) noexcept = default;
const GhldParams& GhldDetector::params() const { return impl_->params; }

void GhldDetector::detect_line(const cv::Mat& bgr8, const Line* prior, Detection& det) {
  impl_->detect(bgr8, prior, min_confidence(), det);
}

// Stage 2 (III-C) for the sky polarity: on the grey image (the sky brighter), on its negative
// (darker), or on both and the candidate dark_candidate_is_sky() picks. The segmentation is
// symmetric in the grey levels, so both share it. Returns the image the sky is brighter in.
const cv::Mat& GhldDetector::Impl::choose_polarity(const cv::Mat& bgr8, const cv::Mat& work, Detection& det) {
  const SkyPolarity pol = params.sky_polarity;
  cascade_filter(seg, work, params.cascade, cascade_ws, cascade);
  cascade_dark.found = false;
  if (pol == SkyPolarity::kBright || (pol == SkyPolarity::kAuto && params.band == SpectralBand::kVisible)) return work;
  cv::bitwise_not(work, negative);  // 255 − g for 8 bits, without a temporary
  cascade_filter(seg, negative, params.cascade, cascade_ws_dark, cascade_dark);
  // kAuto: the sky lies above the ground in a camera that is not upside down. In a grey frame the
  // dark candidate is the sky when it lies above the bright one's centroid, or is the only one;
  // a colour frame keeps the bright sky of daylight. A thermal band takes the dark one always.
  bool dark = cascade_dark.found;
  if (pol == SkyPolarity::kDark)
    dark = dark || !cascade.found;
  else if (params.band == SpectralBand::kThermal)
    dark = true;  // no dark candidate: the dark side's reason
  else if (dark)
    dark = is_grey_frame(bgr8) && (!cascade.found || cascade_dark.sky.centroid.y < cascade.sky.centroid.y);
  if (!dark) return work;
  std::swap(cascade, cascade_dark);  // cascade: the sky's; cascade_dark: the warm ground's, if any
  det.sky_darker = true;
  return negative;
}

// Stages 1–2 (III-B, III-C) and the sky growing: the sky mask at the processing resolution.
bool GhldDetector::Impl::find_sky(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale,
                                  Detection& det) {
  seg = segment_graph(work, params.segment, seg_ws);
  const cv::Mat& sky_bright = choose_polarity(bgr8, work, det);
  if (!cascade.found) {
    no_horizon(det, cascade.reason_code, cascade.reason);
    release_mask(det);
    return false;
  }
  if (det.sky_mask.empty()) std::swap(det.sky_mask, spare_mask);  // a released mask's buffer
  if (det.sky_darker && cascade_dark.found) {
    sky_short_of_ground(seg, sky_bright, cascade, cascade_dark.sky.label, grow_ws, det.sky_mask);
  } else {
    grow_sky(seg, sky_bright, cascade, params.grow, grow_ws, det.sky_mask);
  }
  det.mask_scale = scale.sx;
  det.sky_score = cascade.sky.score;
  det.sky_centroid_px = scale.to_input(cascade.sky.centroid);
  return true;
}

// The line in input pixels, on the input frame's own edges when the refinement is on; returns
// the sharpness factor of the confidence.
double GhldDetector::Impl::place_line(const cv::Mat& bgr8, const ProcessingScale& scale, Detection& det) {
  det.line = scale.line_to_input(line.line);
  double sharpness = 1.0;
  if (params.edges.enabled) {
    boundary_in.clear();
    for (auto& p : line.boundary) boundary_in.push_back(scale.to_input(p));
    refine::refine_on_edges(gray, det.line, boundary_in, params.edges, edge_ws, edge,
                            det.sky_darker ? refine::EdgeSide::kGround : refine::EdgeSide::kSky);
    if (edge.found) {
      det.line = edge.line;
      det.boundary_px = edge.points;
    }
    // A wide transition: the edge may lie in the haze below the horizon. On the dehazed frame
    // the haze's shape places the line whether or not an edge was found, either way.
    haze.hazy = !det.sky_darker && edge.found && edge.transition_px > kHazeTransitionFraction * bgr8.rows;
    // A glare pocket shows only on the frame's own levels: the dehazed pass takes the first's.
    if (!dehazed_pass && edge.glare_pocket) glare_in_frame = true;
    if (haze.hazy || (dehazed_pass && !det.sky_darker)) {
      refine::HazeHorizonParams haze_params = params.haze;
      if (haze_params.glare_stops_knee && (dehazed_pass ? glare_in_frame : edge.glare_pocket))
        haze_params.knee_reach_fraction = 0;
      const auto fit = refine::place_in_haze(haze_gray, det.line, haze_params, haze_ws, dehazed_pass);
      haze.placed = fit.moved;
      haze.sigma_px = fit.sigma_px;
    }
    // No edge with contrast under the line: nothing in the image marks a horizon there. For the
    // haze model, a line placed in haze is as sharp as its place is certain: 2σ taken as the
    // transition's width (the other confidences keep the edge's).
    sharpness = edge.found ? refine::sharpness_factor(edge, params.edges, bgr8.size()) : 0.0;
    if (haze.placed && params.confidence.calibrated && params.confidence.haze)
      sharpness = std::clamp(1.0 - 2.0 * haze.sigma_px / (params.edges.width_tolerance * bgr8.rows), 0.0, 1.0);
  }
  if (det.boundary_px.empty())
    for (auto& p : line.inliers) det.boundary_px.push_back(scale.to_input(p));
  for (int i : line.ransac_inliers) det.segments_px.push_back(scale.segment_to_input(line.segments[size_t(i)]));
  return sharpness;
}

// `report_at`: the confidence the detector reports lines at (Detector::min_confidence).
void GhldDetector::Impl::detect(const cv::Mat& bgr8, const Line* prior, double report_at, Detection& det) {
  report_confidence = report_at;
  reset_detection(det);
  if (bgr8.empty() || bgr8.type() != CV_8UC3) throw Error("GHLD: expected an 8-bit 3-channel image");
  const std::string too_small = too_small_reason(bgr8.size());
  if (!too_small.empty()) {
    no_horizon(det, Reason::kImageTooSmall, too_small);
    release_mask(det);
    return;
  }
  cv::cvtColor(bgr8, gray, cv::COLOR_BGR2GRAY);
  normalise_exposure(gray, params.exposure);
  haze_gray = gray;
  glyph_strokes = 0;
  fill_glyphs_now = params.glyphs.enabled;
  detect_passes(bgr8, prior, det);
  // What the filter took for glyphs may be the scene's own (a hot road in a far field, a wisp
  // of cloud): a frame with strokes and no line to report is read as it is too, and that line
  // kept where it is firm. A weak line of the frame as it is may be the glyphs' own.
  if (glyph_strokes == 0 || (det.has_horizon && det.confidence >= report_at)) return;
  fill_glyphs_now = false;
  reset_detection(as_is_det);
  detect_passes(bgr8, prior, as_is_det);
  if (as_is_det.has_horizon && as_is_det.confidence >= params.glyphs.firm_confidence) std::swap(det, as_is_det);
}

// The passes over the frame and the checks of their line.
void GhldDetector::Impl::detect_passes(const cv::Mat& bgr8, const Line* prior, Detection& det) {
  glare_in_frame = false;
  run_pass(bgr8, prior, det);
  dehazed_pass_if_hazy(bgr8, prior, det);
  refuse_inverted_grey(bgr8, det);
  refuse_uneven_cold_sky(det);
  refuse_sky_below_line(det);
}

// A grey frame's sky side is read from the frame alone (choose_polarity), and its line with the
// sky below it means a camera flying inverted only under that reading: under the other polarity
// (a thin cold sky above warm ground that the dark side's filters missed, or a bright sky over
// dark ground) the sky lies above the same boundary. Cameras fly upright far more often (as in
// try_other_side), so such a line is given as the candidate. A colour frame's bright sky is
// daylight's, and its inverted lines (a roll past 90°) stand; so do lines of a polarity the
// caller fixed.
bool GhldDetector::Impl::inverted_grey(const cv::Mat& bgr8, const Detection& det) const {
  return params.sky_polarity == SkyPolarity::kAuto && det.has_horizon && !sky_above(det.line) && is_grey_frame(bgr8);
}

void GhldDetector::Impl::refuse_inverted_grey(const cv::Mat& bgr8, Detection& det) const {
  if (!inverted_grey(bgr8, det)) return;
  // With the band known the side was told, and a field's edge or an inverted camera is what is left.
  refuse(det, Reason::kInvertedGrey,
         params.band == SpectralBand::kUnknown
             ? "a grey frame's line has its sky below it: the frame alone cannot tell its side"
             : "a grey frame's line has its sky below it: a field's edge, or a camera flying inverted");
}

// GhldParams::max_sky_unevenness: a cold sky's radiance depends on the elevation, not on the
// place along the horizon, so a dark side that varies along the line while it hardly rises
// toward it is a cool field seen from above, not an even sky. A bright sky is left to the
// cascade and the calibrated confidence: daylight's sun glare and clouds vary along the horizon.
bool GhldDetector::Impl::uneven_cold_sky(const Detection& det, double* uneven) const {
  if (params.max_sky_unevenness <= 0 || params.even_sky_ramp <= 0 || !det.has_horizon || !det.sky_darker) return false;
  if (!(sky_ramp(gray, det.line) < params.even_sky_ramp)) return false;
  const double u = sky_unevenness(gray, det.sky_mask, det.mask_scale, det.line);
  if (uneven) *uneven = u;
  return u > params.max_sky_unevenness;
}

// Whether the final checks (refuse_inverted_grey, refuse_uneven_cold_sky, refuse_sky_below_line)
// let a line stand.
bool GhldDetector::Impl::stands(const cv::Mat& bgr8, const Detection& det) const {
  return det.has_horizon && !inverted_grey(bgr8, det) && !uneven_cold_sky(det) && !sky_below_line(det);
}

// Of two lines of a cold sky, `alt` replaces `det` when the final checks let it stand and not
// `det`, or when they treat both alike and `alt` is the more confident: a line they would refuse
// never wins over one they let stand, however confident.
bool GhldDetector::Impl::prefer(const cv::Mat& bgr8, const Detection& alt, const Detection& det) const {
  if (!alt.has_horizon) return false;
  // Each check measures the sky along a line: ask only what can change the answer.
  if (alt.confidence > det.confidence) return stands(bgr8, alt) || !stands(bgr8, det);
  return !stands(bgr8, det) && stands(bgr8, alt);
}

void GhldDetector::Impl::refuse_uneven_cold_sky(Detection& det) const {
  double uneven = 0;
  if (!uneven_cold_sky(det, &uneven)) return;
  char why[160];
  std::snprintf(why, sizeof why,
                "the sky side varies along the line (%.3f > %.3f of the range) without rising toward it: a field, "
                "not an even sky",
                uneven, params.max_sky_unevenness);
  refuse(det, Reason::kUnevenSky, why);
}

// GhldParams::min_ground_share: the share of the line's ground side, beyond 2 % of the input's
// height from it, that the sky mask leaves out. Row by row on the mask, the ground side is the
// run of columns on one side of the line's crossing (the line is straight there).
bool GhldDetector::Impl::sky_below_line(const Detection& det, double* ground_share) const {
  if (params.min_ground_share <= 0 || !det.has_horizon || det.evidence.haze_placed || det.sky_mask.empty())
    return false;
  const Line& l = det.line;
  const double s = det.mask_scale, band = 0.02 * det.sky_mask.rows * s;
  const int w = det.sky_mask.cols;
  int64_t ground = 0, sky = 0;
  for (int y = 0; y < det.sky_mask.rows; ++y) {
    // Input x where the distance reaches −band on this row, in mask columns: the ground side is
    // x below it where a > 0, above it where a < 0 (a = 0: the whole row or none of it).
    const double t = -band - l.b * ((y + 0.5) * s - 0.5) - l.c;
    int x0 = 0, x1 = w;
    if (l.a > 0) {
      x1 = int(std::clamp(std::ceil((t / l.a + 0.5) / s - 0.5), 0.0, double(w)));
    } else if (l.a < 0) {
      x0 = int(std::clamp(std::floor((t / l.a + 0.5) / s - 0.5) + 1.0, 0.0, double(w)));
    } else if (!(t > 0)) {
      continue;
    }
    const uint8_t* m = det.sky_mask.ptr<uint8_t>(y);
    ground += std::max(0, x1 - x0);
    for (int x = x0; x < x1; ++x) sky += m[x] != 0;
  }
  if (ground == 0) return false;
  const double share = 1.0 - double(sky) / double(ground);
  if (ground_share) *ground_share = share;
  return share < params.min_ground_share;
}

void GhldDetector::Impl::refuse_sky_below_line(Detection& det) const {
  double share = 1;
  if (!sky_below_line(det, &share)) return;
  char why[160];
  std::snprintf(why, sizeof why,
                "the line's ground side is %.0f %% sky (under %.0f %% ground): it splits no sky from ground",
                100.0 * (1.0 - share), 100.0 * params.min_ground_share);
  refuse(det, Reason::kSkyBelowLine, why);
}

// Haze (GhldParams::auto_dehaze): where the line's transition is wide, or a colour frame shows no
// sky at all, the stages run again on the dehazed frame, and the haze's shape in the input's own
// grey levels places that pass's line. The more confident of the two lines is kept. The dark
// channel prior needs colour, so a grey frame without a sky is left as it is.
void GhldDetector::Impl::dehazed_pass_if_hazy(const cv::Mat& bgr8, const Line* prior, Detection& det) {
  if (!params.auto_dehaze) return;
  if (!(haze.hazy || (!det.has_horizon && !is_grey_frame(bgr8)))) return;
  std::swap(gray, gray_input);
  const cv::Mat dehazed = hsv::dehaze(bgr8, hsv::DehazeParams{}, dehaze_ws);
  cv::cvtColor(dehazed, gray, cv::COLOR_BGR2GRAY);
  haze_gray = gray_input;
  reset_detection(dehazed_det);
  dehazed_pass = true;
  run_pass(dehazed, prior, dehazed_det);
  dehazed_pass = false;
  std::swap(gray, gray_input);
  // Only the haze model was fitted on this pass's evidence, so only a line the haze placed can
  // be scored against the first pass's. Dehazing divides by the transmission, which is least in
  // the sky, so the dehazed sky is the frame's noisiest part and its brightest component is
  // often the fogged band under the horizon, whose side the mask cannot tell: an inverted line
  // from this pass is not taken, since cameras fly upright far more often (as in try_other_side).
  // Where the first pass has no line it is the candidate.
  if (!dehazed_det.has_horizon || !dehazed_det.evidence.haze_placed) return;
  if (!sky_above(dehazed_det.line)) {
    if (det.has_horizon) return;
    std::swap(det, dehazed_det);
    refuse(det, Reason::kInvertedInHaze,
           "the thick-haze pass's line has its sky below it: the dehazed frame cannot tell its side");
    return;
  }
  if (!det.has_horizon || dehazed_det.confidence > det.confidence) std::swap(det, dehazed_det);
}

// One pass of the stages over `bgr8` (the grey image in `gray`).
void GhldDetector::Impl::run_pass(const cv::Mat& bgr8, const Line* prior, Detection& det) {
  haze = PassHaze{};
  const cv::Mat& work = without_glyphs(to_processing_size(gray, params.process_max_side, small, resize_scratch));
  const ProcessingScale scale(bgr8.size(), work.size());
  if (!find_sky(bgr8, work, scale, det)) return;
  line_from_sky(bgr8, work, scale, prior, det);
  try_other_side(bgr8, work, scale, prior, det);
  if (det.sky_darker && cascade_dark.found && params.even_sky_ramp > 0) try_even_sky(bgr8, work, scale, prior, det);
  if (det.sky_darker && cascade_dark.found && cascade_dark.rival_found && params.warm_band_max_angle_deg > 0)
    try_warmer_ground(bgr8, work, scale, prior, det);
  if (cascade.rival_found && !det.sky_darker && !dehazed_pass && params.confidence.calibrated)
    try_rival_sky(bgr8, work, scale, prior, det);
  if (params.cold_rival_sky && det.sky_darker && cascade.rival.label >= 0) {
    const bool field = cool_field_sky();
    if (field || !stands(bgr8, det) || det.confidence < report_confidence)
      try_colder_sky(bgr8, work, scale, prior, field, det);
  }
  refuse_sky_beyond_line(bgr8, work, scale, det);
}

// SkyBeyondParams: a bright sky that lies on both sides of the pass's line. The test reads the
// pass's segmentation, so it runs here rather than with the final checks.
void GhldDetector::Impl::refuse_sky_beyond_line(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale,
                                                Detection& det) const {
  if (!params.sky_beyond.enabled || !det.has_horizon || det.sky_darker || det.sky_mask.empty()) return;
  const SkyBeyond b = find_sky_beyond(seg, cascade, work, det.sky_mask, scale.line_to_processing(det.line), bgr8, scale,
                                      params.sky_beyond);
  if (!b.found) return;
  char why[200];
  std::snprintf(why, sizeof why,
                "a region like the sky (%.1f %% of the frame, %.2f of the height beyond the line) lies on the line's "
                "ground side: the horizon is not straight (an uncalibrated wide lens?)",
                100.0 * b.size_fraction, b.distance);
  refuse(det, Reason::kSkyBeyondLine, why);
}

// The processing image with an overlay's glyphs filled in (GlyphParams), or itself. The glyphs
// are found on the input's own pass and filled in the dehazed pass's image too: the overlay lies
// in the same place, and dehazing lifts the sky's and the sea's noise into strokes of contrast.
const cv::Mat& GhldDetector::Impl::without_glyphs(const cv::Mat& work) {
  if (!fill_glyphs_now) return work;
  const int window = glyph_window_px(params.glyphs.window_fraction, work.size());
  if (!dehazed_pass) glyph_strokes = find_glyphs(work, window, params.glyphs.min_contrast, glyph_ws);
  if (glyph_strokes == 0) return work;
  fill_glyphs(work, window, glyph_ws, unglyphed);
  return unglyphed;
}

// Stage 3 (III-D) on det.sky_mask, with the prior in processing pixels, then the line placed on
// the input's edges and scored.
void GhldDetector::Impl::line_from_sky(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale,
                                       const Line* prior, Detection& det, BoundaryPart part) {
  std::optional<Line> prior_p;
  if (prior && prior->valid()) prior_p = scale.line_to_processing(*prior);
  extract_horizon_line(det.sky_mask, params.line, line_ws, prior_p ? &*prior_p : nullptr, line, part);
  if (!line.found) {
    no_horizon(det, line.reason_code, line.reason);
    return;
  }
  det.has_horizon = true;
  score_line(work, bgr8.size(), place_line(bgr8, scale, det), prior, det);
}

// A sky band (a hazy or glowing strip between the ground and a darker upper sky) has two long
// boundary parts, one on each side. Step 2 keeps the larger, which may be the band's upper side
// (a ragged edge in a smooth gradient has more pixels than a straight horizon); the line on the
// other part is found and scored on the same mask. The mask cannot tell which side of a band is
// sky (a band of hazy ground under a clear sky looks the same), so uprightness (the sky above the
// line) breaks the tie, since cameras fly upright far more often than inverted: an upright line
// replaces an inverted one, and of two upright lines the more confident is kept. An inverted
// first line tries any second part; an upright one only a part of second_part_fraction of its
// size, a band's other side rather than a stray piece. An inverted line never replaces the first.
void GhldDetector::Impl::try_other_side(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale,
                                        const Line* prior, Detection& det) {
  const double frac = params.line.second_part_fraction;
  const bool first_upright = sky_above(det.line);
  const bool large = line.second_part_points >= frac * double(line.boundary.size());
  if (!det.has_horizon || frac <= 0 || line.second_part_points < params.line.min_boundary_points ||
      (first_upright && !large))
    return;
  const PassHaze was = haze;
  reset_detection(other_det);
  det.sky_mask.copyTo(other_det.sky_mask);
  other_det.mask_scale = det.mask_scale;
  other_det.sky_score = det.sky_score;
  other_det.sky_darker = det.sky_darker;
  other_det.sky_centroid_px = det.sky_centroid_px;
  haze = PassHaze{};
  line_from_sky(bgr8, work, scale, prior, other_det, BoundaryPart::kSecond);
  if (other_det.has_horizon && sky_above(other_det.line) && (!first_upright || other_det.confidence > det.confidence)) {
    std::swap(det, other_det);
    return;
  }
  haze = was;
}

// The cascade's rival sky (CascadeResult::rival), grown and its line found and scored like the
// chosen one's: the line with the higher calibrated confidence is kept.
void GhldDetector::Impl::try_rival_sky(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale,
                                       const Line* prior, Detection& det) {
  const PassHaze was = haze;
  reset_detection(rival_det);
  {
    const RivalAsSky as_sky(cascade, params.cascade.size_fraction, double(work.total()));
    grow_sky(seg, work, cascade, params.grow, grow_ws, rival_det.sky_mask);
    rival_det.mask_scale = scale.sx;
    rival_det.sky_score = cascade.sky.score;
    rival_det.sky_centroid_px = scale.to_input(cascade.sky.centroid);
    haze = PassHaze{};
    line_from_sky(bgr8, work, scale, prior, rival_det);
  }
  if (rival_det.has_horizon && (!det.has_horizon || rival_det.confidence > det.confidence)) {
    std::swap(det, rival_det);
    return;
  }
  haze = was;
}

// A thin cold sky behind a cool field: the cascade's colder rival (CascadeResult::rival of the
// cold side), grown, where the first line would not be reported (GhldParams::cold_rival_sky) or
// its sky is a cool field (`field`: GhldParams::cool_field_share).
void GhldDetector::Impl::try_colder_sky(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale,
                                        const Line* prior, bool field, Detection& det) {
  const PassHaze was = haze;
  reset_detection(rival_det);
  {
    const RivalAsSky as_sky(cascade, params.cascade.size_fraction, double(work.total()));
    grow_sky(seg, negative, cascade, params.grow, grow_ws, rival_det.sky_mask);
    line_on_cold_mask(bgr8, work, scale, prior, rival_det);
  }
  // A cool field's line, however confident, gives way to the colder sky's that would be reported.
  const bool over_field =
      field && rival_det.has_horizon && rival_det.confidence >= report_confidence && stands(bgr8, rival_det);
  if (over_field || prefer(bgr8, rival_det, det)) {
    std::swap(det, rival_det);
    return;
  }
  haze = was;
}

// GhldParams::cool_field_share, on the negative (colder is brighter there): whether the cold
// sky the cascade chose lies less than that share of the way from the frame's mean level to its
// colder rival's.
bool GhldDetector::Impl::cool_field_sky() const {
  if (params.cool_field_share <= 0 || cascade.rival.label < 0) return false;
  const double to_rival = cascade.rival.mean_intensity - cascade.image_mean;
  return to_rival > 0 && cascade.sky.mean_intensity - cascade.image_mean < params.cool_field_share * to_rival;
}

namespace {
// The mean grey level of `g` over the band d0 … d1 px (every 2 px) from the chord p1–p2 toward
// `sky`, at 32 places along it; NaN where fewer than 2 samples per row of the band fall inside.
double band_mean(const cv::Mat& g, cv::Point2d p1, cv::Point2d p2, cv::Point2d sky, double d0, double d1) {
  constexpr int kAlong = 32;
  const double ax = (p2.x - p1.x) / kAlong, ay = (p2.y - p1.y) / kAlong;
  const double x_end = g.cols - 0.5, y_end = g.rows - 0.5;
  int sum = 0, n = 0, rows = 0;
  for (double d = d0; d <= d1; d += 2.0, ++rows) {
    const double x0 = p1.x + 0.5 * ax + sky.x * d, y0 = p1.y + 0.5 * ay + sky.y * d;
    for (int i = 0; i < kAlong; ++i) {
      const double x = x0 + ax * i, y = y0 + ay * i;
      if (!(x > -0.5 && y > -0.5 && x < x_end && y < y_end)) continue;
      sum += g.ptr<uint8_t>(int(y + 0.5))[int(x + 0.5)];  // nearest pixel
      ++n;
    }
  }
  return n >= 2 * rows ? double(sum) / n : std::nan("");
}

// The spread between the grey levels under which 1 % and 99 % of the frame's pixels lie (every
// eighth row and column), at least 1.
int level_spread(const cv::Mat& g) {
  int hist[256] = {0};
  for (int y = 0; y < g.rows; y += 8) add_histogram_u8(g.ptr<uint8_t>(y), (g.cols + 7) / 8, 8, hist);
  int64_t n = 0;
  for (int v : hist) n += v;
  int lo = -1, hi = 0;
  int64_t acc = 0;
  for (int v = 0; v < 256; ++v) {
    acc += hist[v];
    if (lo < 0 && acc >= n / 100) lo = v;
    if (acc <= n - n / 100) hi = v;
  }
  return std::max(1, hi - std::max(lo, 0));
}

// The median of the first n values of `v` (reordered).
template <typename T, size_t N>
double median_of(std::array<T, N>& v, int n) {
  std::nth_element(v.begin(), v.begin() + n / 2, v.begin() + n);
  return double(v[size_t(n / 2)]);
}

// GhldParams::max_sky_unevenness: how much the sky side's level varies along `line` beyond a
// quadratic trend, over the frame's spread. The band 0.02–0.10 × the height into the sky is cut
// into 16 cells along the chord; each cell's level is the median of its samples on the sky mask
// (so glyphs and clutter the mask left out do not count), the cells' levels are detrended by a
// least-squares quadratic, and the spread of the residuals is their median absolute deviation
// (×1.4826, σ for Gaussian residuals). NaN with fewer than 8 cells half on the mask.
double sky_unevenness(const cv::Mat& g, const cv::Mat& mask, double mask_scale, const Line& line) {
  cv::Point2d p1, p2;
  if (!clip_to_image(line, g.size(), p1, p2) || mask.empty()) return std::nan("");
  constexpr int kCells = 16, kAlong = 8, kDeep = 12, kSamples = kAlong * kDeep;
  const cv::Point2d sky(line.a, line.b), along = p2 - p1;
  const double h = g.rows, inv = 1.0 / mask_scale;
  std::array<uint8_t, kSamples> cell{};
  std::array<double, kCells> k{}, level{}, residual{};
  int cells = 0;
  for (int c = 0; c < kCells; ++c) {
    int n = 0;
    for (int i = 0; i < kAlong; ++i) {
      const cv::Point2d q = p1 + along * (0.05 + 0.9 * (c * kAlong + i + 0.5) / (kCells * kAlong));
      for (int j = 0; j < kDeep; ++j) {
        const cv::Point2d s = q + sky * (h * (0.02 + 0.08 * (j + 0.5) / kDeep));
        const int x = int(std::lround(s.x)), y = int(std::lround(s.y));
        const int mx = int(s.x * inv), my = int(s.y * inv);
        if (x < 0 || y < 0 || x >= g.cols || y >= g.rows || mx >= mask.cols || my >= mask.rows) continue;
        if (mask.ptr<uint8_t>(my)[mx] == 0) continue;
        cell[size_t(n++)] = g.ptr<uint8_t>(y)[x];
      }
    }
    if (2 * n < kSamples) continue;
    k[size_t(cells)] = c;
    level[size_t(cells++)] = median_of(cell, n);
  }
  if (2 * cells < kCells) return std::nan("");
  cv::Matx33d ata = cv::Matx33d::zeros();
  cv::Vec3d atb(0, 0, 0);
  for (int i = 0; i < cells; ++i) {
    const cv::Vec3d r(1.0, k[size_t(i)], k[size_t(i)] * k[size_t(i)]);
    ata += r * r.t();
    atb += r * level[size_t(i)];
  }
  const cv::Vec3d q = ata.solve(atb, cv::DECOMP_CHOLESKY);
  for (int i = 0; i < cells; ++i) {
    const double x = k[size_t(i)];
    residual[size_t(i)] = level[size_t(i)] - (q[0] + q[1] * x + q[2] * x * x);
  }
  const double mid = median_of(residual, cells);
  for (int i = 0; i < cells; ++i) residual[size_t(i)] = std::abs(residual[size_t(i)] - mid);
  return 1.4826 * median_of(residual, cells) / level_spread(g);
}

// GhldParams::even_sky_ramp: how much a cold sky's mean level rises toward `line` (sky
// positive), over the frame's spread; NaN where the far band leaves the frame (a thin sky).
double sky_ramp(const cv::Mat& g, const Line& line) {
  cv::Point2d p1, p2;
  if (!clip_to_image(line, g.size(), p1, p2)) return std::nan("");
  const cv::Point2d sky(line.a, line.b);
  const double h = g.rows;
  return (band_mean(g, p1, p2, sky, 0.01 * h, 0.02 * h) - band_mean(g, p1, p2, sky, 0.08 * h, 0.13 * h)) /
         level_spread(g);
}
}  // namespace

// GhldParams::even_sky_ramp: under an even sky the mask is also split from the ground by seeded
// growing (sky_grow.hpp split_sky_from_ground), and the line `prefer` picks is kept.
void GhldDetector::Impl::try_even_sky(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale,
                                      const Line* prior, Detection& det) {
  if (!det.has_horizon || !(sky_ramp(gray, det.line) < params.even_sky_ramp)) return;
  const PassHaze was = haze;
  reset_detection(even_det);
  split_sky_from_ground(seg, negative, cascade, cascade_dark.sky.label, grow_ws, even_det.sky_mask);
  line_on_cold_mask(bgr8, work, scale, prior, even_det);
  if (prefer(bgr8, even_det, det)) {
    std::swap(det, even_det);
    return;
  }
  haze = was;
}

// The line of a second cold-sky mask, already in `alt.sky_mask`, found and scored as the first's.
void GhldDetector::Impl::line_on_cold_mask(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale,
                                           const Line* prior, Detection& alt) {
  alt.sky_darker = true;
  alt.mask_scale = scale.sx;
  alt.sky_score = cascade.sky.score;
  alt.sky_centroid_px = scale.to_input(cascade.sky.centroid);
  haze = PassHaze{};
  line_from_sky(bgr8, work, scale, prior, alt);
}

// GhldParams::warm_band_max_angle_deg: under a narrow lens a clear sky's warming toward the horizon
// spans much of the frame, and the segmentation cuts it into bands along the horizon; the
// cascade's warm side may then be such a band, the cold sky's mask stops above it and its line
// lies in the sky. The warmest border component (CascadeResult::rival of the warm side) is
// tried as the ground: a line parallel to the first within the limit, on its ground side (a band
// of the sky's ramp follows the horizon) and the one `prefer` picks, is kept.
void GhldDetector::Impl::try_warmer_ground(const cv::Mat& bgr8, const cv::Mat& work, const ProcessingScale& scale,
                                           const Line* prior, Detection& det) {
  if (!det.has_horizon) return;
  const PassHaze was = haze;
  reset_detection(even_det);
  sky_short_of_ground(seg, negative, cascade, cascade_dark.rival.label, grow_ws, even_det.sky_mask);
  line_on_cold_mask(bgr8, work, scale, prior, even_det);
  const Line &first = det.line, &warm = even_det.line;
  cv::Point2d p1, p2;
  const bool along = even_det.has_horizon && clip_to_image(warm, bgr8.size(), p1, p2) &&
                     first.a * warm.a + first.b * warm.b > std::cos(params.warm_band_max_angle_deg * CV_PI / 180.0) &&
                     first.signed_distance(0.5 * (p1 + p2)) < 0;
  if (along && prefer(bgr8, even_det, det)) {
    std::swap(det, even_det);
    return;
  }
  haze = was;
}

// The evidence behind the line and the confidence from it: how sky-like the component is (its
// score (3)), how much of its boundary the line explains (a ragged tree line or a wrong
// component explains little), how much smoother it is than the rest (sky is smooth; a bright
// field is not), how sharp the edge is (a hazy transition leaves the position uncertain), and
// where the line lies in the frame and against its points.
void GhldDetector::Impl::score_line(const cv::Mat& work, cv::Size input, double sharpness, const Line* prior,
                                    Detection& det) {
  LineEvidence& ev = det.evidence;
  ev.sky_score = det.sky_score;
  ev.support = line.support;
  ev.smoothness = smoothness_factor(work, det.sky_mask);
  ev.sharpness = sharpness;
  ev.thin_sky = cascade.thin_sky;
  ev.sky_darker = det.sky_darker;
  ev.against_prior = prior && prior->valid() && !agrees_with_prior(det.line, *prior, input);
  ev.haze_placed = haze.placed;
  // The boundary's geometry is measured against the band fit's line, the one the confidence's
  // model takes, not the floor under a ragged skyline.
  measure_line_geometry(edge.found && !haze.placed ? edge.band_line : det.line, det.boundary_px, input, ev);
  det.confidence = confidence_from_evidence(ev, params.confidence);
}

}  // namespace horizon::ghld
