// horizon compare PRED.csv REFERENCE.csv : error statistics of raw, Kalman and Gaussian roll and
// pitch against a reference attitude, in the layout of seed 000's Table I, and a plot like its
// Fig. 13 (d)–(e).
#include "commands.hpp"

#include "horizon/attitude.hpp"
#include "horizon/tracker.hpp"
#include "io/csv.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace horizon::cli {

namespace {
struct CompareArgs {
  std::string pred, ref, plot = "compare.png";
  double fps = 0;
  double meas_sigma_roll = 0.3, meas_sigma_pitch = 0.5;
  double jerk_roll = KalmanParams{}.roll_jerk_psd, jerk_pitch = KalmanParams{}.pitch_jerk_psd;
  double init_accel_roll = KalmanParams{}.roll_init_accel_sigma_deg_s2;
  double init_accel_pitch = KalmanParams{}.pitch_init_accel_sigma_deg_s2;
};

double num(const std::vector<std::string>& r, int c) {
  if (c < 0 || size_t(c) >= r.size() || r[size_t(c)].empty()) return std::nan("");
  try { return std::stod(r[size_t(c)]); } catch (...) { return std::nan(""); }
}

struct Series { std::vector<double> t, ref_roll, ref_pitch, roll[4], pitch[4]; std::vector<bool> has; };  // raw, kalman, gaussian, as written

void stats(const std::vector<double>& e, double& mean, double& var, int& n) {
  n = 0; mean = 0; var = 0;
  for (double x : e) if (std::isfinite(x)) { mean += x; ++n; }
  if (!n) { mean = var = std::nan(""); return; }
  mean /= n;
  for (double x : e) if (std::isfinite(x)) var += (x - mean) * (x - mean);
  var /= n;
}

void plot(const Series& s, const std::string& path) {
  const int W = 1400, H = 800, pad = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t0 = s.t.front(), t1 = std::max(s.t.back(), t0 + 1e-3);
  const cv::Scalar colours[3] = {{150, 150, 150}, {200, 80, 0}, {0, 0, 220}};
  for (int panel = 0; panel < 2; ++panel) {
    const std::vector<double>& ref = panel == 0 ? s.ref_roll : s.ref_pitch;
    const std::vector<double>* series = panel == 0 ? s.roll : s.pitch;
    double lo = 1e9, hi = -1e9;
    for (double v : ref) if (std::isfinite(v)) { lo = std::min(lo, v); hi = std::max(hi, v); }
    for (int k = 0; k < 3; ++k) for (double v : series[k]) if (std::isfinite(v)) { lo = std::min(lo, v); hi = std::max(hi, v); }
    if (hi <= lo) { hi = lo + 1; }
    const int top = pad + panel * (H / 2), bottom = top + H / 2 - 2 * pad + 20;
    auto P = [&](double t, double v) {
      return cv::Point(pad + int((t - t0) / (t1 - t0) * (W - 2 * pad)), bottom - int((v - lo) / (hi - lo) * (bottom - top)));
    };
    cv::rectangle(img, {pad, top}, {W - pad, bottom}, {0, 0, 0}, 1);
    char label[96];
    std::snprintf(label, sizeof label, "%s (deg): %.1f .. %.1f   reference black, raw grey, Kalman blue, Gaussian red",
                  panel == 0 ? "roll" : "pitch", lo, hi);
    cv::putText(img, label, {pad, top - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
    auto draw = [&](const std::vector<double>& v, const cv::Scalar& c, bool dots) {
      cv::Point prev(-1, -1);
      for (size_t i = 0; i < v.size(); ++i) {
        if (!std::isfinite(v[i])) { prev = {-1, -1}; continue; }
        const cv::Point q = P(s.t[i], v[i]);
        if (dots) cv::circle(img, q, 2, c, cv::FILLED);
        else if (prev.x >= 0) cv::line(img, prev, q, c, 2, cv::LINE_AA);
        prev = q;
      }
    };
    draw(series[0], colours[0], true);
    draw(ref, {0, 0, 0}, false);
    draw(series[1], colours[1], false);
    draw(series[2], colours[2], false);
  }
  cv::putText(img, "time (s)", {W / 2, H - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw Error(path + ": cannot write the plot");
}

int run_compare(const CompareArgs& a) {
  const CsvTable p = read_csv(a.pred, "prediction table"), r = read_csv(a.ref, "reference table");
  const int p_frame = p.column("frame"), p_t = p.column("t_s"), p_has = p.column("has_horizon");
  int p_roll = p.column("roll_raw_deg"), p_pitch = p.column("pitch_raw_deg");
  const int p_roll_written = p.column("roll_deg"), p_pitch_written = p.column("pitch_deg");
  if (p_roll < 0) { p_roll = p_roll_written; p_pitch = p_pitch_written; }
  const int r_frame = r.column("frame"), r_t = r.column("t_s"), r_roll = r.column("roll_deg"), r_pitch = r.column("pitch_deg");
  if (p_roll < 0 || p_pitch < 0) throw Error(a.pred + ": no roll_deg/pitch_deg columns (expected horizon detect output)");
  if (r_roll < 0 || r_pitch < 0) throw Error(a.ref + ": no roll_deg/pitch_deg columns");
  const bool by_frame = p_frame >= 0 && r_frame >= 0 && r_t < 0;
  std::map<long, size_t> ref_by_frame;
  std::vector<std::pair<double, size_t>> ref_by_t;
  for (size_t i = 0; i < r.rows.size(); ++i) {
    if (r_frame >= 0) ref_by_frame[long(num(r.rows[i], r_frame))] = i;
    if (r_t >= 0) ref_by_t.emplace_back(num(r.rows[i], r_t), i);
  }
  std::sort(ref_by_t.begin(), ref_by_t.end());
  TrackerParams kp, gp;
  kp.filter = "kalman";
  gp.filter = "gaussian";
  kp.kalman.roll_meas_sigma_deg = gp.kalman.roll_meas_sigma_deg = a.meas_sigma_roll;
  kp.kalman.pitch_meas_sigma_deg = gp.kalman.pitch_meas_sigma_deg = a.meas_sigma_pitch;
  kp.kalman.roll_jerk_psd = a.jerk_roll;
  kp.kalman.pitch_jerk_psd = a.jerk_pitch;
  kp.kalman.roll_init_accel_sigma_deg_s2 = a.init_accel_roll;
  kp.kalman.pitch_init_accel_sigma_deg_s2 = a.init_accel_pitch;
  Tracker kal(kp), gau(gp);
  Series s;
  for (const auto& row : p.rows) {
    const long frame = p_frame >= 0 ? long(num(row, p_frame)) : -1;
    double t = p_t >= 0 ? num(row, p_t) : std::nan("");
    if (!std::isfinite(t) && a.fps > 0 && frame >= 0) t = frame / a.fps;
    if (!std::isfinite(t)) throw Error(a.pred + ": rows need t_s (or give --fps)");
    // The matching reference row: by frame, else the nearest time within 20 ms.
    long ri = -1;
    if (by_frame || (r_t < 0 && r_frame >= 0)) {
      auto it = ref_by_frame.find(frame);
      if (it != ref_by_frame.end()) ri = long(it->second);
    } else if (!ref_by_t.empty()) {
      auto it = std::lower_bound(ref_by_t.begin(), ref_by_t.end(), std::make_pair(t, size_t(0)));
      double best = 1e9;
      for (auto j : {it, it == ref_by_t.begin() ? it : it - 1})
        if (j != ref_by_t.end() && std::fabs(j->first - t) < best) { best = std::fabs(j->first - t); ri = long(j->second); }
      if (best > 0.02) ri = -1;
    }
    if (ri < 0) continue;
    const bool has = p_has < 0 || num(row, p_has) == 1;
    std::optional<Attitude> z;
    if (has && std::isfinite(num(row, p_roll))) z = Attitude{num(row, p_roll), num(row, p_pitch)};
    const TrackerOutput ko = kal.update(t, z), go = gau.update(t, z);
    s.t.push_back(t);
    s.ref_roll.push_back(num(r.rows[size_t(ri)], r_roll));
    s.ref_pitch.push_back(num(r.rows[size_t(ri)], r_pitch));
    s.roll[0].push_back(z ? z->roll_deg : std::nan(""));
    s.pitch[0].push_back(z ? z->pitch_deg : std::nan(""));
    s.roll[1].push_back(ko.has_attitude ? ko.attitude.roll_deg : std::nan(""));
    s.pitch[1].push_back(ko.has_attitude ? ko.attitude.pitch_deg : std::nan(""));
    s.roll[2].push_back(go.has_attitude ? go.attitude.roll_deg : std::nan(""));
    s.pitch[2].push_back(go.has_attitude ? go.attitude.pitch_deg : std::nan(""));
    s.roll[3].push_back(num(row, p_roll_written));
    s.pitch[3].push_back(num(row, p_pitch_written));
    s.has.push_back(has);
  }
  if (s.t.empty()) throw Error(a.pred + " and " + a.ref + ": no rows match (by frame or by t_s)");
  std::printf("horizon compare %s against %s (%zu matched frames)\n", a.pred.c_str(), a.ref.c_str(), s.t.size());
  std::printf("| Attitude | Mean of raw error (°) | Variance of raw error (°²) | Mean of Kalman error (°) | "
              "Variance of Kalman error (°²) | Mean of Gaussian error (°) | Variance of Gaussian error (°²) | frames raw/Kalman/Gaussian |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  double raw_sigma[2] = {0, 0};
  for (int angle = 0; angle < 2; ++angle) {
    double mean[3], var[3];
    int n[3];
    for (int k = 0; k < 3; ++k) {
      std::vector<double> e;
      const auto& v = angle == 0 ? s.roll[k] : s.pitch[k];
      const auto& ref = angle == 0 ? s.ref_roll : s.ref_pitch;
      for (size_t i = 0; i < v.size(); ++i) e.push_back(angle == 0 ? wrap_deg_180(v[i] - ref[i]) : v[i] - ref[i]);
      stats(e, mean[k], var[k], n[k]);
    }
    raw_sigma[angle] = std::sqrt(var[0]);
    std::printf("| %s | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %d/%d/%d |\n", angle == 0 ? "Roll" : "Pitch", mean[0], var[0],
                mean[1], var[1], mean[2], var[2], n[0], n[1], n[2]);
  }
  if (p.column("roll_raw_deg") >= 0) {  // the file was filtered: its own roll_deg/pitch_deg too
    double mr, vr, mp, vp, gap_max = 0;
    int nr, np, without = 0, gap_n = 0;
    std::vector<double> er, ep;
    for (size_t i = 0; i < s.t.size(); ++i) {
      er.push_back(wrap_deg_180(s.roll[3][i] - s.ref_roll[i]));
      ep.push_back(s.pitch[3][i] - s.ref_pitch[i]);
      if (!std::isfinite(s.roll[3][i])) ++without;
      else if (!s.has[i]) { ++gap_n; gap_max = std::max({gap_max, std::fabs(er.back()), std::fabs(ep.back())}); }
    }
    stats(er, mr, vr, nr);
    stats(ep, mp, vp, np);
    std::printf("as written in %s (roll_deg, pitch_deg): roll mean %.4f° var %.4f°², pitch mean %.4f° var %.4f°²; "
                "%d frames without attitude; %d frames without horizon, max error there %.3f°\n",
                a.pred.c_str(), mr, vr, mp, vp, without, gap_n, gap_max);
  }
  std::printf("raw error sigma: roll %.4f°, pitch %.4f° (the Kalman measurement noise: --meas-sigma-roll/--meas-sigma-pitch)\n",
              raw_sigma[0], raw_sigma[1]);
  // The process noise and the initial-acceleration prior, from the same offline statistics:
  // replay the raw detections through the Kalman filter with the measured σ, first for q on a
  // log grid (10² … 10⁶ deg²/s⁵, four per decade), then at that q for the prior σ of the initial
  // acceleration (3 … 3000 °/s²), and keep, per angle, the value with the smallest error
  // variance. Choose them on one flight and use them on others (scripts/flight_table.sh does),
  // not on the flight they were chosen on.
  TrackerParams replay_params = kp;
  replay_params.kalman.roll_meas_sigma_deg = std::max(raw_sigma[0], 1e-3);
  replay_params.kalman.pitch_meas_sigma_deg = std::max(raw_sigma[1], 1e-3);
  auto replay_variance = [&](const TrackerParams& tp, double var[2]) {
    Tracker tr(tp);
    std::vector<double> e[2];
    for (size_t i = 0; i < s.t.size(); ++i) {
      std::optional<Attitude> z;
      if (std::isfinite(s.roll[0][i])) z = Attitude{s.roll[0][i], s.pitch[0][i]};
      const TrackerOutput o = tr.update(s.t[i], z);
      if (!o.has_attitude) continue;
      e[0].push_back(wrap_deg_180(o.attitude.roll_deg - s.ref_roll[i]));
      e[1].push_back(o.attitude.pitch_deg - s.ref_pitch[i]);
    }
    for (int angle = 0; angle < 2; ++angle) {
      double m;
      int n;
      stats(e[angle], m, var[angle], n);
      if (n == 0) var[angle] = 1e300;
    }
  };
  // Per angle, the value among `values` (set on both angles by `set`) with the least variance.
  auto sweep = [&](const std::vector<double>& values, const auto& set, double best[2], double best_var[2]) {
    best_var[0] = best_var[1] = 1e300;
    for (const double value : values) {
      TrackerParams tp = replay_params;
      set(tp.kalman, value);
      double v[2];
      replay_variance(tp, v);
      for (int angle = 0; angle < 2; ++angle)
        if (v[angle] < best_var[angle]) { best_var[angle] = v[angle]; best[angle] = value; }
    }
  };
  std::vector<double> q_grid;
  for (int step = 0; step <= 16; ++step) q_grid.push_back(std::pow(10.0, 2.0 + step / 4.0));
  double best_q[2] = {0, 0}, best_var[2];
  sweep(q_grid, [](KalmanParams& k, double q) { k.roll_jerk_psd = k.pitch_jerk_psd = q; }, best_q, best_var);
  std::printf("process noise with the least Kalman error variance on this run (at the raw sigma): "
              "--jerk-psd-roll %.3g --jerk-psd-pitch %.3g (variance %.4f, %.4f deg²)\n",
              best_q[0], best_q[1], best_var[0], best_var[1]);
  replay_params.kalman.roll_jerk_psd = best_q[0];
  replay_params.kalman.pitch_jerk_psd = best_q[1];
  double best_accel[2] = {0, 0}, best_accel_var[2];
  sweep({3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0},
        [](KalmanParams& k, double sigma) { k.roll_init_accel_sigma_deg_s2 = k.pitch_init_accel_sigma_deg_s2 = sigma; },
        best_accel, best_accel_var);
  std::printf("initial acceleration prior with the least variance at that process noise: "
              "--init-accel-sigma-roll %.3g --init-accel-sigma-pitch %.3g (variance %.4f, %.4f deg²)\n",
              best_accel[0], best_accel[1], best_accel_var[0], best_accel_var[1]);
  plot(s, a.plot);
  std::printf("plot: %s\n", a.plot.c_str());
  return 0;
}
}  // namespace

Runner add_compare(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* c = app.add_subcommand("compare", "Raw, Kalman and Gaussian errors against a reference attitude (Table I, Fig. 13)");
  c->add_option("pred", a->pred, "horizon detect output (CSV)")->required();
  c->add_option("reference", a->ref, "Reference attitude CSV with roll_deg,pitch_deg and frame or t_s (e.g. truth.csv)")->required();
  c->add_option("--plot", a->plot, "PNG plot of the three against the reference")->capture_default_str();
  c->add_option("--fps", a->fps, "Frame rate when the prediction has no t_s");
  c->add_option("--meas-sigma-roll", a->meas_sigma_roll, "Kalman measurement noise of roll, deg")->capture_default_str();
  c->add_option("--meas-sigma-pitch", a->meas_sigma_pitch, "Kalman measurement noise of pitch, deg")->capture_default_str();
  c->add_option("--jerk-psd-roll", a->jerk_roll, "Kalman process noise of roll, deg²/s⁵")->capture_default_str();
  c->add_option("--jerk-psd-pitch", a->jerk_pitch, "Kalman process noise of pitch, deg²/s⁵")->capture_default_str();
  c->add_option("--init-accel-sigma-roll", a->init_accel_roll, "Kalman prior σ of the initial roll acceleration, deg/s²")
      ->capture_default_str();
  c->add_option("--init-accel-sigma-pitch", a->init_accel_pitch, "Kalman prior σ of the initial pitch acceleration, deg/s²")
      ->capture_default_str();
  return [a] { return run_compare(*a); };
}

}  // namespace horizon::cli
