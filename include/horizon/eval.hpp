// Evaluation against labelled horizon datasets (the layout of horizon-uav-dev: images/,
// masks/sky/, label.csv) with the metrics in common use for them.
#pragma once

#include "horizon/pipeline.hpp"
#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace horizon {

// label.csv: `filename,slope,offset` or `filename,has_horizon,slope,offset`; the horizon is
// y = slope·x + offset·H in pixels (x right, y down, origin at the top-left pixel).
struct LineLabel {
  std::string filename;
  bool has_horizon = true;
  double slope = 0, offset = 0;
  Line line(cv::Size size) const;  // orientation arbitrary
};
std::vector<LineLabel> read_labels(const std::string& csv_path);

// Per-frame line metrics.
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
struct LineErrors {
  double angle_deg = kNaN;  // min(|Δθ|, 180 − |Δθ|)
  double rho_px = kNaN;     // |Δρ| of the Hesse normal forms (normal with n_y ≥ 0, origin top-left)
  double rho_rel = kNaN;    // |Δρ| / H
  double hlw = kNaN;        // max vertical gap at the left and right borders / H
  bool pass = false;        // angle < 5° and |Δρ|/H < 5 %
};
LineErrors line_errors(const Line& predicted, const Line& truth, cv::Size size);
double hesse_rho(const Line& l);  // ρ with n_y ≥ 0 (n_x ≥ 0 when n_y = 0)
// Area under the cumulative HLW error curve up to max_error, in [0, 1]; missing = +inf.
double hlw_auc(const std::vector<double>& errors, double max_error = 0.25);
double mask_iou(const cv::Mat& predicted, const cv::Mat& truth);  // both CV_8U, non-zero = sky

struct FrameEval {
  std::string filename;
  bool truth_has = true, predicted_has = false;
  bool has_line = false;  // a line was found: predicted_has, or a candidate under min_confidence
  LineErrors err;         // of the reported horizon (predicted_has)
  LineErrors line_err;    // of the line, reported or candidate (pass = false without a true horizon)
  // The line's sky side holds less of the labelled sky (masks/sky/) than its ground side: its roll
  // is 180° off, and it fails the pass test wherever it lies. False without a mask.
  bool inverted = false;
  double iou = kNaN;
  double confidence = 0;  // of the line, reported or candidate
  double ms = 0;
  std::string error;   // decoding error, if any
  std::string reason;  // why no horizon
  FrameResult result;
};

// How far the confidence can be trusted, over the frames with a line, reported or a candidate
// under min_confidence (a line on a frame without a horizon never passes):
//   bins           per confidence bin [k/n, (k+1)/n): how many frames and how many pass;
//   risk_coverage  the frames sorted by confidence, most confident first; point k is (coverage
//                  k/n, risk = the fraction of the first k that fail) — the curve a threshold on
//                  the confidence walks along;
//   aurc           the mean risk over the curve (0 = every line passes, or the failures have the
//                  lowest confidences).
struct ReliabilityBin {
  double lo = 0, hi = 0;
  int frames = 0, passed = 0;
};
struct Reliability {
  std::vector<ReliabilityBin> bins;
  std::vector<std::pair<double, double>> risk_coverage;
  double aurc = kNaN;
};
Reliability reliability(const std::vector<FrameEval>& frames, int n_bins = 10);

struct EvalSummary {
  int frames = 0, decode_errors = 0;
  int tp = 0, fn = 0, fp = 0, tn = 0;  // has-horizon confusion (truth × predicted)
  double pass_rate = 0;                // over frames with a true horizon
  double mean_angle_deg = 0, median_angle_deg = 0, mean_rho_px = 0, mean_rho_rel = 0;  // over detected
  double hlw_auc = 0;
  double mean_iou = kNaN;
  double ms_mean = 0, ms_median = 0, ms_p90 = 0;
  int confident_wrong = 0;  // pass fails while confidence ≥ 0.5
  int inverted = 0;         // reported horizons with the sky on the wrong side (FrameEval::inverted)
  Reliability reliability;
};

struct EvalOptions {
  std::string dataset;  // folder with images/, label.csv and optionally masks/sky/
  PipelineOptions pipeline;
  std::function<void(int done, int total)> progress;  // optional
  // Keep only "blue-sky" frames: at least this fraction of the labelled sky (masks/sky/) passes
  // the second paper's colour rule H ∈ [0.5, 0.7], S ≥ 0.3. 0 = all frames.
  double blue_sky_min_fraction = 0;
};

// Fraction of the sky pixels of `truth_mask` whose colour passes H ∈ [0.5, 0.7] and S ≥ 0.3.
double blue_sky_fraction(const cv::Mat& bgr8, const cv::Mat& truth_mask);

std::vector<FrameEval> evaluate_dataset(const EvalOptions& options);
EvalSummary summarise(const std::vector<FrameEval>& frames);

// Median and percentile helpers (copy the data).
double median_of(std::vector<double> v);
double percentile_of(std::vector<double> v, double q);

}  // namespace horizon

namespace horizon {
// Roll and pitch errors (estimate − truth) over the frames that have both.
struct AttitudeErrorStats {
  int n = 0;
  double roll_rmse = kNaN, roll_bias = kNaN, roll_max = kNaN;
  double pitch_rmse = kNaN, pitch_bias = kNaN, pitch_max = kNaN;
};
struct AttitudeSample {
  Attitude estimate, truth;
};
AttitudeErrorStats attitude_error_stats(const std::vector<AttitudeSample>& samples);
}  // namespace horizon
