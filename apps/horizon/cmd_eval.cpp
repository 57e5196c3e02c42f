// horizon eval DATASET : line metrics, has-horizon confusion, latency; attitude errors where the
// dataset carries a truth.csv (frames from `horizon simulate`).
#include "commands.hpp"
#include "common.hpp"

#include "horizon/eval.hpp"
#include "horizon/frame_source.hpp"
#include "horizon/ghld.hpp"
#include "horizon/image.hpp"
#include "horizon/overlay.hpp"
#include "horizon/sim.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

namespace fs = std::filesystem;

namespace horizon::cli {

namespace {
struct EvalArgs {
  std::string dataset;
  std::string out_dir;
  int worst = 12;
  double blue_sky = 0;
  std::string row_label;  // --row: print one Markdown table row instead of the report
  CommonArgs common;
};

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void print_attitude(const char* name, const AttitudeErrorStats& s) {
  std::printf("  %-22s n=%d  roll RMSE %.3f° bias %+.3f° max %.2f°   pitch RMSE %.3f° bias %+.3f° max %.2f°\n", name,
              s.n, s.roll_rmse, s.roll_bias, s.roll_max, s.pitch_rmse, s.pitch_bias, s.pitch_max);
}

nlohmann::json stats_json(const AttitudeErrorStats& s) {
  return {{"n", s.n},
          {"roll_rmse_deg", num(s.roll_rmse)},
          {"roll_bias_deg", num(s.roll_bias)},
          {"roll_max_deg", num(s.roll_max)},
          {"pitch_rmse_deg", num(s.pitch_rmse)},
          {"pitch_bias_deg", num(s.pitch_bias)},
          {"pitch_max_deg", num(s.pitch_max)}};
}

// The reliability table and the risk–coverage curve at a few coverages.
void print_reliability(const Reliability& r) {
  std::printf("  confidence reliability (frames with a line: how many pass, by confidence)\n");
  for (const auto& b : r.bins) {
    if (b.frames == 0) continue;
    std::printf("    %.1f-%.1f: %4d frames, %5.1f %% pass\n", b.lo, b.hi, b.frames, 100.0 * b.passed / b.frames);
  }
  if (r.risk_coverage.empty()) return;
  std::printf("  risk-coverage (most confident first): AURC %.4f;", r.aurc);
  for (const double c : {0.25, 0.5, 0.75, 1.0}) {
    const size_t k = std::min(r.risk_coverage.size() - 1, size_t(std::ceil(c * double(r.risk_coverage.size()))) - 1);
    std::printf(" %.0f %% kept: %.1f %% fail%s", 100 * r.risk_coverage[k].first, 100 * r.risk_coverage[k].second,
                c < 1.0 ? "," : "\n");
  }
}

nlohmann::json reliability_json(const Reliability& r) {
  nlohmann::json bins = nlohmann::json::array(), curve = nlohmann::json::array();
  for (const auto& b : r.bins)
    bins.push_back({{"from", b.lo}, {"to", b.hi}, {"frames", b.frames}, {"passed", b.passed}});
  for (const auto& [coverage, risk] : r.risk_coverage) curve.push_back({coverage, risk});
  return {{"bins", bins}, {"risk_coverage", curve}, {"aurc", num(r.aurc)}};
}

void print_report(const EvalArgs& a, const EvalSummary& s) {
  std::printf("horizon eval %s  (method %s%s, preset %s, %d frames)\n", a.dataset.c_str(), method_name(a.common.method),
              a.common.dehaze ? " + dehaze" : "", preset_name(a.common.preset), s.frames);
  std::printf("  %-28s %8.2f %%\n", "pass (angle<5°, |Δρ|/H<5%)", 100 * s.pass_rate);
  std::printf("  %-28s %8.3f °   (median %.3f °)\n", "mean angle error", s.mean_angle_deg, s.median_angle_deg);
  std::printf("  %-28s %8.2f px  (%.2f %% of H)\n", "mean |Δρ|", s.mean_rho_px, 100 * s.mean_rho_rel);
  std::printf("  %-28s %8.2f %%\n", "HLW AUC (to 0.25)", 100 * s.hlw_auc);
  std::printf("  %-28s %8.4f\n", "mean sky-mask IoU", s.mean_iou);
  std::printf("  %-28s TP %d  FN %d  FP %d  TN %d\n", "has-horizon confusion", s.tp, s.fn, s.fp, s.tn);
  std::printf("  %-28s %d\n", "confident wrong (conf≥0.5)", s.confident_wrong);
  std::printf("  %-28s %d\n", "sky upside down", s.inverted);
  std::printf("  %-28s mean %.3f  median %.3f  p90 %.3f ms\n", "detection time", s.ms_mean, s.ms_median, s.ms_p90);
  if (s.decode_errors) std::printf("  %-28s %d\n", "unreadable frames", s.decode_errors);
  print_reliability(s.reliability);
}

nlohmann::json summary_json(const EvalArgs& a, const EvalSummary& s) {
  nlohmann::json j;
  j["dataset"] = a.dataset;
  j["method"] = method_name(a.common.method);
  j["preset"] = preset_name(a.common.preset);
  j["dehaze"] = a.common.dehaze;
  j["min_confidence"] = a.common.min_confidence;
  if (a.common.method == Method::kGhld) {  // the model behind the confidence
    const auto m =
        (a.common.preset == Preset::kPaper ? ghld::GhldParams::paper() : ghld::GhldParams::tuned()).confidence;
    j["confidence_model"] = {{"calibrated", m.calibrated}, {"bias", m.bias}, {"weights", m.weights}};
    if (m.dark) j["confidence_model"]["dark"] = {{"bias", m.dark->bias}, {"weights", m.dark->weights}};
    if (m.haze) j["confidence_model"]["haze"] = {{"bias", m.haze->bias}, {"weights", m.haze->weights}};
  }
  j["summary"] = {{"frames", s.frames},
                  {"pass_rate", num(s.pass_rate)},
                  {"mean_angle_deg", num(s.mean_angle_deg)},
                  {"median_angle_deg", num(s.median_angle_deg)},
                  {"mean_rho_px", num(s.mean_rho_px)},
                  {"mean_rho_rel", num(s.mean_rho_rel)},
                  {"hlw_auc", num(s.hlw_auc)},
                  {"mean_iou", num(s.mean_iou)},
                  {"confusion", {{"tp", s.tp}, {"fn", s.fn}, {"fp", s.fp}, {"tn", s.tn}}},
                  {"confident_wrong", s.confident_wrong},
                  {"inverted", s.inverted},
                  {"decode_errors", s.decode_errors},
                  {"ms_mean", num(s.ms_mean)},
                  {"ms_median", num(s.ms_median)},
                  {"ms_p90", num(s.ms_p90)},
                  {"reliability", reliability_json(s.reliability)}};
  return j;
}

// Attitude against the renderer's truth, both models, and the paper model's error by |roll|.
void attitude_against_truth(const EvalArgs& a, const std::vector<FrameEval>& frames, nlohmann::json& j) {
  const fs::path truth_path = fs::path(a.dataset) / "truth.csv";
  if (!fs::exists(truth_path)) return;
  {
    std::map<std::string, SimTruth> truth;
    for (auto& t : read_truth_csv(truth_path.string())) truth[t.filename] = t;
    std::vector<AttitudeSample> pin, pap;
    std::map<int, std::vector<AttitudeSample>> pap_by_roll, pin_by_roll;
    for (const auto& f : frames) {
      auto it = truth.find(f.filename);
      if (it == truth.end() || !f.result.has_attitude) continue;
      pin.push_back({f.result.attitude_pinhole, it->second.attitude});
      pap.push_back({f.result.attitude_paper, it->second.attitude});
      const int bin = std::min(5, int(std::fabs(it->second.attitude.roll_deg) / 15.0));
      pap_by_roll[bin].push_back(pap.back());
      pin_by_roll[bin].push_back(pin.back());
    }
    const auto sp = attitude_error_stats(pin), sq = attitude_error_stats(pap);
    std::printf("attitude against truth.csv:\n");
    print_attitude("pinhole model", sp);
    print_attitude("paper model (4)-(6)", sq);
    std::printf("  by |roll| (pitch RMSE, pinhole vs paper):\n");
    nlohmann::json bins = nlohmann::json::array();
    for (auto& [bin, v] : pap_by_roll) {
      const auto a1 = attitude_error_stats(pin_by_roll[bin]), a2 = attitude_error_stats(v);
      std::printf("    |roll| %2d-%2d°: n=%3d  pinhole %.3f°  paper %.3f° (bias %+.3f°)\n", bin * 15, bin * 15 + 15,
                  a2.n, a1.pitch_rmse, a2.pitch_rmse, a2.pitch_bias);
      bins.push_back({{"roll_from_deg", bin * 15},
                      {"roll_to_deg", bin * 15 + 15},
                      {"pinhole", stats_json(a1)},
                      {"paper", stats_json(a2)}});
    }
    j["attitude"] = {{"pinhole", stats_json(sp)}, {"paper", stats_json(sq)}, {"paper_by_roll", bins}};
  }
}

nlohmann::json evidence_json(const LineEvidence& e) {
  return {{"sky_score", e.sky_score},
          {"support", e.support},
          {"smoothness", e.smoothness},
          {"sharpness", e.sharpness},
          {"sky_fraction", e.sky_fraction},
          {"residual", e.residual},
          {"span", e.span},
          {"thin_sky", e.thin_sky},
          {"sky_darker", e.sky_darker},
          {"against_prior", e.against_prior},
          {"haze_placed", e.haze_placed}};
}

nlohmann::json per_frame_json(const std::vector<FrameEval>& frames) {
  nlohmann::json per = nlohmann::json::array();
  for (const auto& f : frames) {
    per.push_back({{"filename", f.filename},
                   {"truth_has", f.truth_has},
                   {"predicted_has", f.predicted_has},
                   {"angle_deg", num(f.err.angle_deg)},
                   {"rho_px", num(f.err.rho_px)},
                   {"hlw", num(f.err.hlw)},
                   {"pass", f.err.pass},
                   {"iou", num(f.iou)},
                   {"confidence", f.confidence},
                   {"candidate", f.result.detection.candidate},
                   {"sky_darker", f.result.detection.sky_darker},
                   {"line_pass", f.truth_has && f.line_err.pass},
                   {"inverted", f.inverted},
                   {"line_angle_deg", num(f.line_err.angle_deg)},
                   {"roll_deg", f.has_line ? num(f.result.attitude.roll_deg) : nullptr},  // of the line
                   {"pitch_deg", f.has_line ? num(f.result.attitude.pitch_deg) : nullptr},
                   {"evidence", evidence_json(f.result.detection.evidence)},
                   {"ms", f.ms},
                   {"reason", f.reason},
                   {"error", f.error}});
  }
  return per;
}

// The worst frames with overlays: failures first, then by HLW error.
void draw_worst(const EvalArgs& a, const std::vector<FrameEval>& frames, const std::string& out_dir) {
  std::vector<const FrameEval*> order;
  for (const auto& f : frames)
    if (f.truth_has || f.predicted_has) order.push_back(&f);
  auto badness = [](const FrameEval* f) {
    if (!f->error.empty()) return 1e9;
    if (f->truth_has != f->predicted_has) return 1e8;
    return (f->err.pass ? 0.0 : 1e6) + (std::isfinite(f->err.hlw) ? f->err.hlw : 1e5);
  };
  std::stable_sort(order.begin(), order.end(), [&](auto* x, auto* y) { return badness(x) > badness(y); });
  const fs::path wdir = fs::path(out_dir) / "worst";
  fs::create_directories(wdir);
  std::printf("worst frames (overlays in %s):\n", wdir.string().c_str());
  const auto labels = read_labels((fs::path(a.dataset) / "label.csv").string());
  std::map<std::string, LineLabel> label_of;
  for (auto& l : labels) label_of[l.filename] = l;
  for (int i = 0; i < std::min<int>(a.worst, int(order.size())); ++i) {
    const FrameEval& f = *order[size_t(i)];
    // A frame without a line (or without a labelled one) has no errors: blanks, not NaN.
    const bool measured = std::isfinite(f.err.angle_deg) && std::isfinite(f.err.rho_px);
    char errors[64];
    if (measured)
      std::snprintf(errors, sizeof errors, "angle %6.2f°  |Δρ| %6.1f px", f.err.angle_deg, f.err.rho_px);
    else
      std::snprintf(errors, sizeof errors, "angle      –   |Δρ|      –    ");
    std::printf("  %-60s %s  %s%s\n", f.filename.c_str(), errors, f.err.pass ? "pass" : "FAIL",
                f.reason.empty() ? "" : ("  (" + f.reason + ")").c_str());
    if (!f.error.empty()) continue;
    cv::Mat img = read_image_bgr8((fs::path(a.dataset) / "images" / f.filename).string());
    cv::Mat ov = draw_overlay(img, f.result, "truth in red");
    cv::Point2d p1, p2;
    auto it = label_of.find(f.filename);
    if (it != label_of.end() && it->second.has_horizon &&
        clip_to_image(it->second.line(img.size()), img.size(), p1, p2))
      cv::line(ov, cv::Point(int(p1.x), int(p1.y)), cv::Point(int(p2.x), int(p2.y)), {0, 0, 255}, 1, cv::LINE_AA);
    cv::imwrite((wdir / (fs::path(f.filename).stem().string() + ".png")).string(), ov);
  }
}

int run_eval(const EvalArgs& a) {
  EvalOptions o;
  o.dataset = a.dataset;
  o.pipeline = make_pipeline_options(a.common);
  o.blue_sky_min_fraction = a.blue_sky;
  Progress progress(a.common.quiet, "eval");
  o.progress = [&](int d, int t) { progress.update(d, t); };
  const auto frames = evaluate_dataset(o);
  progress.finish();
  const EvalSummary s = summarise(frames);
  const std::string out_dir = a.out_dir.empty() ? "out/eval" : a.out_dir;
  fs::create_directories(out_dir);
  if (!a.row_label.empty()) {
    std::printf("| %s | %.1f %% | %.3f° | %.1f %% | %.2f ms | %d / %d |\n", a.row_label.c_str(), 100 * s.pass_rate,
                s.mean_angle_deg, 100 * s.hlw_auc, s.ms_median, s.confident_wrong, s.frames);
    return s.decode_errors ? 1 : 0;
  }
  print_report(a, s);
  nlohmann::json j = summary_json(a, s);
  attitude_against_truth(a, frames, j);
  j["frames"] = per_frame_json(frames);
  const std::string json_path = (fs::path(out_dir) / "eval.json").string();
  std::ofstream(json_path) << j.dump(1) << '\n';
  draw_worst(a, frames, out_dir);
  std::printf("JSON: %s\n", json_path.c_str());
  return s.decode_errors ? 1 : 0;
}
}  // namespace

Runner add_eval(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* c = app.add_subcommand("eval", "Evaluate on a labelled dataset (images/, masks/sky/, label.csv)");
  c->add_option("dataset", args->dataset, "Dataset folder")->required();
  c->add_option("--out,-o", args->out_dir, "Folder for eval.json and the worst frames' overlays (default out/eval)");
  c->add_option("--worst", args->worst, "How many worst frames to list and draw")->capture_default_str();
  c->add_option("--blue-sky", args->blue_sky,
                "Only frames where at least this fraction of the labelled sky is blue by the second paper's rule (H in "
                "[0.5, 0.7], S >= 0.3)");
  c->add_option("--row", args->row_label,
                "Print only one Markdown table row with this label (pass, angle, AUC, time, confident wrong)");
  add_common_options(c, args->common);
  return [args] { return run_eval(*args); };
}

}  // namespace horizon::cli
