// Graph-based horizon line detection, GHLD (Xu, Yan, Ma, Guo: "Graph-Based Horizon Line
// Detection for UAV Navigation", seed 000, Section III):
//   segment (III-B) → cascade filter (III-C) → line extraction (III-D, Algorithm 1),
// and, beyond the paper, sky growing and edge refinement at input resolution.
// Each stage's parameters are a struct whose defaults are the paper's values; GhldParams::paper()
// is the published set and GhldParams::tuned() our default. Parameters are validated once, when a
// detector is built; the stage functions behind it take them as valid.
#pragma once

#include "horizon/detector.hpp"

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace horizon::ghld {

// Stage 1, the modified Felzenszwalb–Huttenlocher segmentation (III-B).
struct SegmentParams {
  int d_n = 3;                  // III-B modification 2: distance between the weighed samples (1 = [28])
  double k = 5.0;               // eq. (2): τ(C) = k/|C| + b
  double b = 3.5;               // eq. (2): constant part of τ
  double thr_w = 6.0;           // eq. (1): |MnW(Cn) − MnW(Cm)| < ThrW (grey levels)
  double thr_i = 50.0;          // eq. (1): |MnI(Cn) − MnI(Cm)| < ThrI (grey levels)
  int thr_s = 100;              // III-B modification 4: components below ThrS pixels are merged
  bool eight_connected = true;  // [28] uses the 8-neighbourhood
  void validate() const;        // throws horizon::Error
};

// Stage 2, the connected-domain cascade (III-C).
struct CascadeParams {
  double size_fraction = 0.1;  // III-C: Thr_size = one tenth of the image size
  double thr_score = 0.6;      // III-C: Thr_score
  // Beyond the paper (tuned preset): take the maxima of (3) over the components that passed the
  // boundary, size and intensity filters, not over all. The paper's maxima come from all
  // components, so a large dark ground with many border pixels pulls a small bright sky's score
  // under Thr_score (a low horizon, nose up); among the plausible candidates it is 1.
  bool score_over_survivors = false;
  // Beyond the paper (tuned preset): when no component survives the size and intensity filters
  // at Thr_size, the cascade runs once more with Thr_size = this fraction of the image, so that
  // a sliver of sky along an edge or in a corner (nose down, low altitude) is still found. The
  // paper's Thr_size rejects small bright patches on the ground; the second pass only runs
  // where no sky-sized component exists, and its result is marked (CascadeResult::thin_sky) so
  // that the confidence weighs it. 0 = the paper's single pass.
  double thin_sky_fraction = 0.0;
  void validate() const;
};

// Beyond the paper: an exposure gain for dark frames. The segmentation's thresholds (1), (2) and
// the edge refinement's contrast are in grey levels, so an underexposed frame (dusk, night, a
// fixed exposure) shrinks every difference and merges the sky with the ground. A frame whose
// grey level at the `percentile` lies under `dark_level` is scaled so that it reaches `target`,
// as a camera's automatic gain would. dark_level = 0: never (the paper).
struct ExposureParams {
  double dark_level = 0.0;   // grey levels
  double target = 200.0;     // grey levels
  double percentile = 0.99;  // of the frame's grey levels
  double max_gain = 8.0;
  void validate() const;
};

// Beyond the paper: an overlay's glyphs (an OSD's text, crosshair and gauges) are strokes one or
// two processing pixels wide in high contrast, light or dark. They lift or lower the mean of the
// component they are drawn over, and their edges join the sky's. Before segmentation, strokes
// narrower than the window that stand out by min_contrast from every region around them are
// filled from their surroundings (image/glyphs.hpp). The scene has such strokes too (a hot road
// far off, a wisp of cloud), so a frame with strokes and no line to report (none, or one under
// Detector::min_confidence) is also read as it is, and that line kept where its confidence
// reaches firm_confidence.
struct GlyphParams {
  bool enabled = false;
  double window_fraction = 0.02;  // of the processing frame's longer side (odd, at least 3 px)
  int min_contrast = 48;          // grey levels
  double firm_confidence = 0.9;   // calibrated confidence (ConfidenceParams)
  void validate() const;
};

// Beyond the paper: in a pinhole's frame all of the sky lies on one side of the horizon. A line
// with a border component beyond it that is as bright as its sky and of its colour, and reaches an
// edge of the frame its sky reaches too, leaves sky out: a horizon curved by a wide lens with no
// calibration, a thin sky showing in two corners. It is the candidate, with
// Reason::kSkyBeyondLine (src/ghld/sky_beyond.hpp). Dark skies are not tested. The detector turns
// it off for frames that are not a pinhole's (DetectorOptions::pinhole_frames).
struct SkyBeyondParams {
  bool enabled = false;
  double min_size_fraction = 0.005;     // of the processing image; smaller pieces are clutter
  double min_distance_fraction = 0.05;  // the piece's centroid beyond the line, × the height
  double max_level_step = 0.25;         // |mean − the sky's mean| ≤ this × (the sky's mean − the image's)
  double max_chroma_step = 0.04;        // L1 distance of the mean (b, g, r) / (b + g + r)
  void validate() const;
};

// Beyond the paper: the sky component absorbs its bright, smooth neighbours (sky_grow.hpp).
struct SkyGrowParams {
  bool enabled = false;
  double max_texture = 6.0;  // grey levels per pixel step; the sky's is typically < 3
  double otsu_margin = 0.0;  // grey levels added to the Otsu threshold
  void validate() const;
};

// Algorithm 1 step 3: LSD [29] with OpenCV's defaults (Grompone von Gioi et al., IPOL 2012).
struct LsdParams {
  double scale = 0.8;        // LSD §4: image resampled by this factor first
  double sigma_scale = 0.6;  // Gaussian σ = sigma_scale / scale
  double quant = 2.0;        // bound on the gradient's quantisation error, in grey levels
  double ang_th_deg = 22.5;  // τ: angle tolerance of the region growing
  double density_th = 0.7;   // minimal density of region points in their rectangle
  int n_bins = 1024;         // pseudo-ordering bins of the gradient norm
  void validate() const;
};

// Stage 3, horizon line extraction (III-D, Algorithm 1).
struct LineParams {
  LsdParams lsd;                       // Alg. 1 step 3
  double band_px = 2.5;                // Alg. 1 step 3: band around the boundary that LSD segments must lie in
  double a_thr_deg = 10.0;             // Alg. 1 step 5: A_thr
  double ransac_threshold_px = 2.0;    // Alg. 1 step 6 (paper silent): endpoint distance to be an inlier
  int ransac_max_hypotheses = 2000;    // Alg. 1 step 6: minimal samples tried (all when fewer)
  double min_segment_length_px = 4.0;  // shorter LSD segments are ignored (paper silent)
  int min_boundary_points = 8;         // fewer boundary points than this: no horizon
  // Beyond the paper: total-least-squares refinement on the boundary points.
  int refine_iterations = 0;     // 0 = the paper's step-7 line as is
  double refine_band_px = 20.0;  // first band; later bands shrink to 3·(robust residual σ)
  double refine_min_band_px = 12.0;
  double refine_min_span_fraction = 0.08;  // the refit's points must span this fraction of the longer image side
  double prior_gain = 1.0;                 // III-E end: how strongly a prior line favours its cluster
  // Beyond the paper: a sky band. When the boundary's second largest part has at least this
  // fraction of the largest part's points (any size when the first line's sky lies below it),
  // the detector also fits a line to it and keeps the upright or the more confident of the two
  // (0 = never: step 2 keeps the largest part only).
  double second_part_fraction = 0.0;
  void validate() const;
};

// Beyond the paper: the confidence of a line from its evidence (LineEvidence in types.hpp).
//   raw (calibrated = false): sky_score · support · smoothness · sharpness, halved when the line
//       disagrees with the prior;
//   calibrated: the probability that the line passes (angle error < 5°, |Δρ| < 5 % of the
//       height), a logistic model p = 1 / (1 + exp(−z)), z = bias + Σ weights[i] · x[i] over
//       x = [log sky_score, log support, log smoothness, log sharpness,
//            log(2 · min(sky_fraction, 1 − sky_fraction)), log residual, log span,
//            sky_darker, thin_sky, against_prior]
//       (factors clamped to [0.01, 1] before the log, the residual to [0.001, 1]). The weights
//       come from scripts/calibrate_confidence.py on the dev set and rendered views
//       (docs/confidence.md says how they were fitted and checked).
//   A line whose sky was taken as the darker side (a thermal camera) has its own model,
//   `dark`, fitted on thermal views: a cold sky's radiance ramp makes its smoothness and
//   sharpness mean something else than in daylight.
//   A line placed by the haze's shape (LineEvidence::haze_placed) has its own model, `haze`,
//   fitted on hazy views: its sharpness is the fit's (the 1σ of the horizon's place, not the
//   width of an edge), and thick haze leaves every other feature weaker than in clear air.
inline constexpr size_t kConfidenceFeatures = 10;
struct ConfidenceModel {
  double bias = 0.0;
  std::array<double, kConfidenceFeatures> weights{};
};
struct ConfidenceParams {
  bool calibrated = false;
  double bias = 0.0;
  std::array<double, kConfidenceFeatures> weights{};
  std::optional<ConfidenceModel> dark;  // unset: the lines of a dark sky use bias and weights too
  std::optional<ConfidenceModel> haze;  // unset: the lines placed in haze use bias and weights too
  void validate() const;
};

struct GhldParams {
  ExposureParams exposure;     // beyond the paper
  GlyphParams glyphs;          // beyond the paper
  SkyBeyondParams sky_beyond;  // beyond the paper
  SegmentParams segment;
  CascadeParams cascade;
  SkyGrowParams grow;  // beyond the paper
  LineParams line;
  refine::EdgeRefineParams edges;  // beyond the paper
  refine::HazeHorizonParams haze;  // beyond the paper
  // Beyond the paper: a frame whose line shows a wide transition under a bright sky, or a colour
  // frame without a sky, is run again behind seed 001's dehazing front end (2.1), and that
  // pass's line is placed by `haze` in the input's own grey levels; the more confident line of
  // the two passes is kept. Clear frames never pay for it.
  bool auto_dehaze = false;
  ConfidenceParams confidence;  // beyond the paper
  int process_max_side = 480;   // IV-A: frames were downsampled to 480×300 for real time
  // Beyond the paper: which side is the sky. The paper's cascade keeps the brighter side
  // (kBright). kAuto runs the cascade for both sides over the same segmentation (it is symmetric
  // in the grey levels). A colour frame comes from a daylight camera and keeps the bright sky; in
  // a grey frame (a thermal or monochrome camera, cascade.hpp is_grey_frame) the darker candidate
  // is the sky when it lies above the brighter one, as a cold sky over warm ground or sea does in
  // thermal infrared, or when it is the only one.
  SkyPolarity sky_polarity = SkyPolarity::kBright;
  // Beyond the paper: what the camera sees (DetectorOptions::band). Under kAuto, kThermal takes
  // the darker candidate as the sky in every frame, colour ones too (a thermal palette), and
  // kVisible the brighter; kUnknown decides as above.
  SpectralBand band = SpectralBand::kUnknown;
  // Beyond the paper, with the sky darker: a clear sky warms steeply toward the horizon (its
  // emissivity rises with the path through the air), and its mask is what the warm ground is not
  // (sky_grow.hpp sky_short_of_ground). Where the sky's mean level rises toward the line, from
  // 0.08–0.13 × the height away to 0.01–0.02 × the height, by less than this share of the frame's
  // 1–99 % range, the sky is even (an overcast deck) and nearly as warm as the far ground, whose
  // pieces along the horizon that complement takes in: the mask is then also split from the
  // ground by seeded growing over the components, and the more confident line kept (a line the
  // final checks would refuse, its sky below it in a grey frame or its sky uneven along it, never
  // wins over one they let stand). 0: never.
  double even_sky_ramp = 0.0;
  // Beyond the paper, with the sky darker: a cold sky's radiance depends on the elevation, not on
  // the place along the horizon. A line whose sky side rises toward it by less than even_sky_ramp
  // and whose level along it (16 cells of the sky mask 0.02–0.10 × the height from the line, less
  // a quadratic trend: detector.cpp sky_unevenness) varies by more than this share of the frame's
  // 1–99 % range (1.4826 × the median absolute deviation) is a cool field's boundary seen from
  // above: it is the candidate, with Reason::kUnevenSky. 0: never.
  double max_sky_unevenness = 0.0;
  // Beyond the paper, with the sky darker: under a narrow lens a clear sky's warming toward the
  // horizon fills much of the frame and is segmented into bands along it, and the warm side the
  // cascade picks may be such a band, leaving the line in the sky. The warmest border component
  // (the warm side's CascadeResult::rival) is then tried as the ground, and its line kept where it
  // is more confident (as for even_sky_ramp, a line the final checks let stand first), on the
  // first line's ground side and within this angle of it (the sky's bands follow the horizon),
  // degrees. 0: never.
  double warm_band_max_angle_deg = 0.0;
  // Beyond the paper, with the sky darker: a thin cold sky is a gradient from the air's warmth at
  // the horizon to the cold zenith, which the segmentation splits into bands of a few per cent of
  // the frame each, so that a cool field of a tenth of the frame or more is the dark component the
  // cascade keeps. Where no line would be reported (none was found, the final checks would
  // refuse it, or its confidence is under Detector::min_confidence), the coldest border
  // component colder than that field and of at least thin_sky_fraction (the dark side's
  // CascadeResult::rival, without its Thr_score, which the large field's size normalises away)
  // is grown as the sky, and its line kept where it is preferred (a line the final checks let
  // stand first, then the more confident). false: never.
  bool cold_rival_sky = false;
  // Beyond the paper, with cold_rival_sky: a clear sky is far colder than any ground, and a cool
  // field barely colder than the frame. Where the cold side's chosen component has a mean level
  // less than this share of the way from the frame's mean to its colder rival's, it is taken for a
  // cool field even though its line would be reported: the rival is grown too, and its line
  // replaces the first where the final checks let it stand and it reaches min_confidence. A
  // cloudy sky lies further toward the rival (clouds are colder than the ground). 0: the rival
  // only where no line would be reported.
  double cool_field_share = 0.0;
  // Beyond the paper: a horizon splits the sky from the ground, so beyond a band of 2 % of the
  // height from the line most of its ground side lies off the sky mask. A line whose ground side
  // is sky mask for more than 1 − this share explains a few pieces of the mask's edge (an
  // overlay's glyphs over a sky seen alone, a corner) and is the candidate, with
  // Reason::kSkyBelowLine. Lines placed in haze are not tested (the fogged ground under them is
  // in the mask), nor lines with no mask pixel beyond that band. 0: never.
  double min_ground_share = 0.0;
  // Beyond the paper: has_horizon only at this confidence (Detector::min_confidence). The paper
  // reports every line it finds: 0.
  double min_confidence = 0.0;

  // The parameters exactly as published (III-B, III-C, Algorithm 1).
  static GhldParams paper();
  // Our default: the paper's stages with the refinements beyond the paper switched on, and the
  // segmentation at 160 px (coarse to fine: the line is placed on the input frame's own edges).
  static GhldParams tuned();
  void validate() const;  // throws horizon::Error
};

// Confidence: from the line's evidence by GhldParams::confidence (the paper preset: the raw
// product; the tuned preset: the calibrated probability that the line passes).
class GhldDetector final : public Detector {
 public:
  explicit GhldDetector(GhldParams params);  // validates; throws horizon::Error
  ~GhldDetector() override;
  GhldDetector(GhldDetector&&) noexcept;
  GhldDetector& operator=(GhldDetector&&) noexcept;
  using Detector::detect;
  std::string name() const override { return "ghld"; }
  const GhldParams& params() const;

 protected:
  void detect_line(const cv::Mat& bgr8, const Line* prior, Detection& out) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace horizon::ghld
