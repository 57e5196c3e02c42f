#include "horizon/csv.hpp"
#include "horizon/eval.hpp"
#include "horizon/frame_source.hpp"
#include "horizon/image.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;

namespace horizon {

std::vector<LineLabel> read_labels(const std::string& path) {
  const CsvTable t = read_csv(path, "label file");
  const int c_file = t.column("filename"), c_has = t.column("has_horizon"), c_slope = t.column("slope"),
            c_off = t.column("offset");
  if (c_file < 0 || c_slope < 0 || c_off < 0)
    throw Error(path + ": expected a header 'filename,slope,offset' or 'filename,has_horizon,slope,offset'");
  std::vector<LineLabel> out;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    LineLabel l;
    try {
      l.filename = t.rows[i].at(size_t(c_file));
      if (c_has >= 0) l.has_horizon = t.cell(i, c_has) == "1";
      if (l.has_horizon) {
        l.slope = std::stod(t.cell(i, c_slope));
        l.offset = std::stod(t.cell(i, c_off));
      }
    } catch (const std::exception&) {
      throw Error(path + ": row " + std::to_string(t.line[i]) + " is malformed: '" + t.raw(i) + "'");
    }
    out.push_back(l);
  }
  return out;
}

double blue_sky_fraction(const cv::Mat& bgr8, const cv::Mat& truth) {
  cv::Mat hsv;
  cv::cvtColor(bgr8, hsv, cv::COLOR_BGR2HSV);
  long long n = 0, blue = 0;
  for (int y = 0; y < hsv.rows; ++y)
    for (int x = 0; x < hsv.cols; ++x)
      if (truth.at<uint8_t>(y, x)) {
        const cv::Vec3b v = hsv.at<cv::Vec3b>(y, x);
        ++n;
        blue += v[0] >= 90 && v[0] <= 126 && v[1] >= 77;  // H·180 ∈ [90, 126], S·255 ≥ 76.5
      }
  return n ? double(blue) / double(n) : 0.0;
}

namespace {
// The labelled sky mask (CV_8U, 255 = sky) of a frame, empty without one of the frame's size.
cv::Mat truth_sky(const fs::path& root, const LineLabel& lab, cv::Size size) {
  const fs::path mask_path = root / "masks" / "sky" / (fs::path(lab.filename).stem().string() + ".png");
  if (!fs::exists(mask_path)) return {};
  try {
    check_image_file(mask_path.string());
  } catch (const Error&) {  // one that cannot be read: the frame is scored without one
    return {};
  }
  cv::Mat truth = cv::imread(mask_path.string(), cv::IMREAD_GRAYSCALE);
  if (truth.empty() || truth.size() != size) return {};
  return truth > 127;
}

// The sky-mask IoU against the labelled mask (NaN without one).
double frame_iou(const cv::Mat& truth, const cv::Mat& img, const Detection& d) {
  if (d.sky_mask.empty() || truth.empty()) return kNaN;
  // The mask covers the active area (the whole frame without bars); outside it, no sky.
  const cv::Rect area = d.active_area_px.empty() ? cv::Rect(0, 0, img.cols, img.rows) : d.active_area_px;
  cv::Mat pred = cv::Mat::zeros(img.size(), CV_8U);
  cv::Mat inside = pred(area);
  cv::resize(d.sky_mask, inside, area.size(), 0, 0, cv::INTER_NEAREST);
  return mask_iou(pred, truth);
}

// Whether the labelled sky lies mostly on the line's ground side (every other pixel counted).
bool sky_inverted(const Line& line, const cv::Mat& truth) {
  long long on_sky_side = 0, on_ground_side = 0;
  for (int y = 0; y < truth.rows; y += 2) {
    const uint8_t* m = truth.ptr<uint8_t>(y);
    for (int x = 0; x < truth.cols; x += 2)
      if (m[x]) ++(line.signed_distance({double(x), double(y)}) > 0 ? on_sky_side : on_ground_side);
  }
  return on_ground_side > on_sky_side;
}

// The metrics of one processed frame: the line's errors (reported or candidate) and the IoU.
// A line with the sky on the wrong side fails, however close it lies to the labelled line.
void score_frame(const fs::path& root, const LineLabel& lab, const cv::Mat& img, FrameEval& fe) {
  const Detection& d = fe.result.detection;
  fe.predicted_has = d.has_horizon;
  fe.reason = d.reason;
  fe.has_line = d.has_horizon || d.candidate;
  fe.confidence = fe.has_line ? d.confidence : 0.0;
  fe.ms = fe.result.ms;
  const cv::Mat truth = truth_sky(root, lab, img.size());
  if (lab.has_horizon && fe.has_line) {
    fe.line_err = line_errors(d.line, lab.line(img.size()), img.size());
    fe.inverted = !truth.empty() && sky_inverted(d.line, truth);
    if (fe.inverted) fe.line_err.pass = false;
  }
  if (d.has_horizon) fe.err = fe.line_err;
  fe.iou = frame_iou(truth, img, d);
}
}  // namespace

std::vector<FrameEval> evaluate_dataset(const EvalOptions& o) {
  const fs::path root(o.dataset);
  if (!fs::is_directory(root))
    throw Error(o.dataset + ": not a folder (expected a dataset with images/ and label.csv)");
  if (!fs::exists(root / "label.csv")) throw Error(o.dataset + ": no label.csv");
  const auto labels = read_labels((root / "label.csv").string());
  Pipeline pipe(o.pipeline);
  std::vector<FrameEval> out;
  out.reserve(labels.size());
  int done = 0;
  for (const auto& lab : labels) {
    FrameEval fe;
    fe.filename = lab.filename;
    fe.truth_has = lab.has_horizon;
    const fs::path img_path = root / "images" / lab.filename;
    cv::Mat img;
    SpectralBand format_band = SpectralBand::kUnknown;
    try {
      img = read_image_bgr8(img_path.string(), kDefaultMaxImagePixels, &format_band);
      if (o.blue_sky_min_fraction > 0) {
        const cv::Mat sky = truth_sky(root, lab, img.size());
        if (sky.empty() || blue_sky_fraction(img, sky) < o.blue_sky_min_fraction) {
          if (o.progress) o.progress(++done, int(labels.size()));
          continue;
        }
      }
      fe.result = pipe.process(img, nullptr, format_band);
    } catch (const Error& e) { fe.error = e.what(); }
    if (fe.error.empty()) score_frame(root, lab, img, fe);
    out.push_back(std::move(fe));
    if (o.progress) o.progress(++done, int(labels.size()));
  }
  return out;
}

EvalSummary summarise(const std::vector<FrameEval>& frames) {
  EvalSummary s;
  s.frames = int(frames.size());
  std::vector<double> angles, rho, rho_rel, hlw, ms, iou;
  int with_truth = 0, passed = 0;
  for (const auto& f : frames) {
    if (!f.error.empty()) { ++s.decode_errors; }
    if (f.truth_has) {
      ++with_truth;
      f.predicted_has ? ++s.tp : ++s.fn;
      if (f.predicted_has) {
        angles.push_back(f.err.angle_deg);
        rho.push_back(f.err.rho_px);
        rho_rel.push_back(f.err.rho_rel);
        hlw.push_back(f.err.hlw);
        passed += f.err.pass;
        s.inverted += f.inverted;
        if (!f.err.pass && f.confidence >= 0.5) ++s.confident_wrong;
      } else {
        hlw.push_back(std::numeric_limits<double>::infinity());
      }
    } else {
      f.predicted_has ? ++s.fp : ++s.tn;
      if (f.predicted_has && f.confidence >= 0.5) ++s.confident_wrong;
    }
    if (f.error.empty()) ms.push_back(f.ms);
    if (std::isfinite(f.iou)) iou.push_back(f.iou);
  }
  auto mean = [](const std::vector<double>& v) {
    double t = 0;
    for (double x : v) t += x;
    return v.empty() ? kNaN : t / double(v.size());
  };
  s.pass_rate = with_truth ? double(passed) / with_truth : kNaN;
  s.mean_angle_deg = mean(angles);
  s.median_angle_deg = median_of(angles);
  s.mean_rho_px = mean(rho);
  s.mean_rho_rel = mean(rho_rel);
  s.hlw_auc = hlw_auc(hlw);
  s.mean_iou = mean(iou);
  s.ms_mean = mean(ms);
  s.ms_median = median_of(ms);
  s.ms_p90 = percentile_of(ms, 0.9);
  s.reliability = reliability(frames);
  return s;
}

Reliability reliability(const std::vector<FrameEval>& frames, int n_bins) {
  Reliability r;
  for (int k = 0; k < n_bins; ++k) r.bins.push_back({double(k) / n_bins, double(k + 1) / n_bins, 0, 0});
  std::vector<std::pair<double, bool>> lines;  // (confidence, passes)
  for (const auto& f : frames) {
    if (!f.has_line) continue;
    const bool pass = f.truth_has && f.line_err.pass;
    lines.emplace_back(f.confidence, pass);
    ReliabilityBin& b = r.bins[size_t(std::clamp(int(f.confidence * n_bins), 0, n_bins - 1))];
    ++b.frames;
    b.passed += pass;
  }
  std::stable_sort(lines.begin(), lines.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  double failed = 0, risk_sum = 0;
  for (size_t k = 0; k < lines.size(); ++k) {
    failed += !lines[k].second;
    const double risk = failed / double(k + 1);
    r.risk_coverage.emplace_back(double(k + 1) / double(lines.size()), risk);
    risk_sum += risk;
  }
  if (!lines.empty()) r.aurc = risk_sum / double(lines.size());
  return r;
}

}  // namespace horizon
