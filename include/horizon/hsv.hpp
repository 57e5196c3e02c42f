// The second paper's methods (seed 001, Section 2: horizon-based horizontal attitude for tilt
// compensation of polarized-light navigation):
//   - the detector: HSV dynamic-threshold sky mask (2.2) → adaptive bilateral Canny on the mask
//     → PPHT (2.3) → the horizon among the segments, and beyond the paper the line placed on
//     the frame's own edges;
//   - the Retinex + dark-channel dehazing front end (2.1), which serves any method.
// HsvParams::paper() is the published set and HsvParams::tuned() our default. Parameters are
// validated once, when a detector is built; the stage functions behind it take them as valid.
#pragma once

#include "horizon/detector.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>

namespace horizon::hsv {

// 2.2: a pixel is sky when H ∈ [h_min, h_max], S ∈ [s_min, s_max] and V ≥ a local threshold.
struct HsvSegmentParams {
  double h_min = 0.5, h_max = 0.7;  // 2.2: sky hue range, H in [0, 1]
  double s_min = 0.3, s_max = 1.0;  // 2.2: saturation range, S in [0, 1]
  int window = 15;                  // 2.2: sliding window for the V threshold (15 × 15)
  double v_margin_max = 0.15;       // our reading of "sensitivity": margin below the median, V in [0, 1]
  double v_sigma_ref = 0.08;        // local σ of V at which the margin vanishes
  double v_min = 0.15;              // darker pixels are never sky
  int bilateral_d = 9;              // 2.2: bilateral smoothing of the threshold map
  double bilateral_sigma_color = 0.1, bilateral_sigma_space = 5.0;
  int close_size = 7;  // 2.2: morphological closing (ellipse, pixels)
  // Beyond the paper (tuned preset): the sky near the horizon is pale (S < 0.3), so the blue
  // mask stops short of the horizon. With grow_pale, bright unsaturated pixels (V ≥ T(x) and V at
  // least the frame's Otsu threshold of V, S < s_min) join the sky when they are connected to the
  // blue mask. A frame without blue still has no seed, so the method still abstains on grey skies.
  bool grow_pale = false;
  void validate() const;
};

// 2.3: the adaptive bilateral filter and Canny thresholds from the gradient's statistics.
struct CannyParams {
  double color_min = 10, color_per_noise = 3.0, color_per_contrast = 0.25;  // 2.3, our σ_color rule
  double space_fraction = 0.01;                                             // 2.3: σ_space × longer side
  double high_percentile = 0.7;                                             // 2.3: T_h from the gradient statistics
  double low_ratio = 0.4;                                                   // 2.3: T_l = low_ratio · T_h
  void validate() const;
};

// 2.3: PPHT and the rule that picks the horizon among its segments.
struct HoughParams {
  double votes_fraction = 0.05, min_length_fraction = 0.08, max_gap_fraction = 0.02;  // 2.3
  double collinear_deg = 3.0, collinear_px = 3.0, agreement_offset_px = 3.0;          // picking rule
  void validate() const;
};

struct HsvParams {
  HsvSegmentParams segment;
  CannyParams canny;
  HoughParams hough;
  refine::EdgeRefineParams edges;  // beyond the paper
  int process_max_side = 480;      // frames larger are downscaled first
  double min_sky_fraction = 0.03;  // a smaller HSV sky mask means "no blue sky": abstain

  static HsvParams paper();  // 2.2–2.3 as published, the line straight from PPHT
  static HsvParams tuned();  // + the line placed on the frame's edges at input resolution
  void validate() const;     // throws horizon::Error
};

// Confidence = the chosen segments' agreement with the mask × the share of the mask's boundary
// the line explains × the edge's sharpness.
class HsvDetector final : public Detector {
 public:
  explicit HsvDetector(HsvParams params);  // validates; throws horizon::Error
  ~HsvDetector() override;
  using Detector::detect;
  std::string name() const override { return "hsv"; }

 protected:
  void detect_line(const cv::Mat& bgr8, const Line* prior, Detection& out) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// 2.1: Retinex + dark-channel dehazing. The illumination L is a Gaussian of the input; A, the
// transmission t and the dehazed L' follow He, Sun and Tang's dark channel prior; the
// reflectance R = I / L is histogram-equalised; the output is R'·L'.
struct DehazeParams {
  double sigma_fraction = 0.03;    // 2.1: Gaussian σ of the illumination, × longer image side
  double patch_fraction = 0.03;    // 2.1 / He et al.: dark-channel patch Ω, × longer image side
  double top_fraction = 0.001;     // 2.1: brightest 0.1 % of the dark channel give A
  double omega = 0.95;             // 2.1: ω, haze kept for depth perception
  double t0 = 0.1;                 // 2.1: lower bound of the transmission
  double clear_percentile = 0.01;  // our haze-free reference d0; 0 = d0 = 0, the paper's t
  double reflectance_gain = -1.0;  // 2.1: weight of the histogram-equalised R (1 = paper, < 0 = by haze)
  int work_divisor = 4;            // L, dark channel and t at 1/work_divisor resolution
  void validate() const;
};

struct DehazeDiagnostics {
  cv::Vec3d atmospheric_light{0, 0, 0};  // A, in [0, 1] per channel (BGR)
  double mean_transmission = 1.0;
  double reflectance_weight = 1.0;  // the weight actually used
};

// BGR 8-bit in, BGR 8-bit out. Throws horizon::Error for another type or invalid parameters.
cv::Mat dehaze(const cv::Mat& bgr8, const DehazeParams& params = {}, DehazeDiagnostics* diagnostics = nullptr);

// No-reference image-quality figures (2.1's Table 2 reports entropy, NRPBM and PBM; we found no
// definition of the latter two we could cite, so we report these instead, named as they are).
struct ImageQuality {
  double entropy_bits = 0;      // Shannon entropy of the 256-bin grey histogram
  double rms_contrast = 0;      // standard deviation of the grey image / 255
  double average_gradient = 0;  // mean of sqrt((gx² + gy²) / 2) of the grey image (grey levels)
};
ImageQuality image_quality(const cv::Mat& bgr8);

// Any detector behind the dehazing front end.
class DehazedDetector final : public Detector {
 public:
  DehazedDetector(std::unique_ptr<Detector> inner, DehazeParams params);  // validates
  ~DehazedDetector() override;
  using Detector::detect;
  std::string name() const override { return inner_->name() + "+dehaze"; }

 protected:
  void detect_line(const cv::Mat& bgr8, const Line* prior, Detection& out) override;

 private:
  struct Workspace;
  std::unique_ptr<Detector> inner_;
  DehazeParams params_;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace horizon::hsv
