// horizon compare PRED.csv REFERENCE.csv : error statistics of raw, Kalman and Gaussian roll and
// pitch against a reference attitude, in the layout of seed 000's Table I, and a plot like its
// Fig. 13 (d)–(e).
#include "commands.hpp"
#include "common.hpp"
#include "compare.hpp"

#include "horizon/attitude.hpp"
#include "horizon/csv.hpp"
#include "horizon/tracker.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

namespace horizon::cli {

namespace {

// A numeric cell; NaN where it is empty (no value) or absent, an error where it is text.
double num(const CsvTable& t, size_t row, int c) { return t.number(row, c, std::nan("")); }

// A frame index cell: −1 where it is empty, an error where it is not a whole number.
long frame_index(const CsvTable& t, size_t row, int c) {
  const double x = num(t, row, c);
  if (std::isnan(x)) return -1;
  if (!(std::fabs(x) < 1e15) || x != std::floor(x))
    throw Error(t.path + ": line " + std::to_string(t.line[row]) + ": frame '" + t.cell(row, c) + "' is not an index");
  return long(x);
}

void stats(const std::vector<double>& e, double& mean, double& var, int& n) {
  n = 0;
  mean = 0;
  var = 0;
  for (double x : e)
    if (std::isfinite(x)) {
      mean += x;
      ++n;
    }
  if (!n) {
    mean = var = std::nan("");
    return;
  }
  mean /= n;
  for (double x : e)
    if (std::isfinite(x)) var += (x - mean) * (x - mean);
  var /= n;
}

// One panel of the plot: its rectangle and the data range it maps.
struct Panel {
  cv::Rect r;
  double t0 = 0, t1 = 1, lo = 0, hi = 1;
  cv::Point at(double t, double v) const {
    return {r.x + int((t - t0) / (t1 - t0) * r.width), r.y + r.height - int((v - lo) / (hi - lo) * r.height)};
  }
};

// A round tick step (1, 2 or 5 × 10^k) giving about `n` ticks over `range`.
double nice_step(double range, int n) {
  const double raw = range / std::max(1, n), p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

// The frame, grid lines and labelled ticks of a panel, and its title.
void draw_axes(cv::Mat& img, const Panel& p, const std::string& title, bool time_labels) {
  const cv::Scalar ink(0, 0, 0), grid(225, 225, 225);
  char buf[32];
  const double vs = nice_step(p.hi - p.lo, 6);
  for (double v = std::ceil(p.lo / vs) * vs; v <= p.hi + 1e-9; v += vs) {
    const int y = p.at(p.t0, v).y;
    cv::line(img, {p.r.x, y}, {p.r.x + p.r.width, y}, grid, 1);
    std::snprintf(buf, sizeof buf, "%g", std::fabs(v) < 1e-9 ? 0.0 : v);
    cv::putText(img, buf, {p.r.x - 52, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  }
  const double ts = nice_step(p.t1 - p.t0, 10);
  for (double t = std::ceil(p.t0 / ts) * ts; t <= p.t1 + 1e-9; t += ts) {
    const int x = p.at(t, p.lo).x;
    cv::line(img, {x, p.r.y}, {x, p.r.y + p.r.height}, grid, 1);
    if (!time_labels) continue;
    std::snprintf(buf, sizeof buf, "%g", t);
    cv::putText(img, buf, {x - 10, p.r.y + p.r.height + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(img, p.r, ink, 1);
  cv::putText(img, title, {p.r.x, p.r.y - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.55, ink, 1, cv::LINE_AA);
}

// A series as a line, or as dots (the raw detections, so that each frame shows).
void draw_series(cv::Mat& img, const Panel& p, const std::vector<double>& t, const std::vector<double>& v,
                 const cv::Scalar& c, bool dots) {
  cv::Point prev(-1, -1);
  for (size_t i = 0; i < v.size() && i < t.size(); ++i) {
    if (!std::isfinite(v[i])) {
      prev = {-1, -1};
      continue;
    }
    const cv::Point q = p.at(t[i], std::clamp(v[i], p.lo, p.hi));
    if (dots)
      cv::circle(img, q, 3, c, cv::FILLED, cv::LINE_AA);
    else if (prev.x >= 0)
      cv::line(img, prev, q, c, 2, cv::LINE_AA);
    prev = q;
  }
}

// The range of the finite values of some series, widened a little.
std::pair<double, double> value_range(std::initializer_list<const std::vector<double>*> all) {
  double lo = 1e300, hi = -1e300;
  for (const auto* v : all)
    for (double x : *v)
      if (std::isfinite(x)) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
  if (!(hi > lo)) return {lo > 1e299 ? -1 : lo - 1, lo > 1e299 ? 1 : lo + 1};
  const double m = 0.05 * (hi - lo);
  return {lo - m, hi + m};
}

std::vector<double> minus(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d(a.size(), std::nan(""));
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) d[i] = a[i] - b[i];
  return d;
}

// Roll and pitch against the reference (raw detections as dots on top, the filters as lines),
// and the filters' errors below.
void plot(const Series& s, const std::string& path) {
  const int W = 1400, H = 1050, left = 80, right = 30;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t0 = s.t.front(), t1 = std::max(s.t.back(), t0 + 1e-3);
  const cv::Scalar raw(0, 140, 255), kalman(200, 80, 0), gaussian(0, 0, 220), ink(0, 0, 0);
  for (int k = 0; k < 2; ++k) {
    const auto& ref = k == 0 ? s.ref_roll : s.ref_pitch;
    const std::vector<double>* v = k == 0 ? s.roll : s.pitch;
    const auto [lo, hi] = value_range({&ref, &v[0], &v[1], &v[2]});
    const Panel p{{left, 40 + k * 340, W - left - right, 290}, t0, t1, lo, hi};
    draw_axes(img, p,
              std::string(k == 0 ? "roll" : "pitch") +
                  " (deg): reference black, raw orange dots, "
                  "Kalman blue, Gaussian red",
              false);
    draw_series(img, p, s.t, ref, ink, false);
    draw_series(img, p, s.t, v[1], kalman, false);
    draw_series(img, p, s.t, v[2], gaussian, false);
    draw_series(img, p, s.t, v[0], raw, true);
  }
  const auto er = minus(s.roll[1], s.ref_roll), ep = minus(s.pitch[1], s.ref_pitch), rr = minus(s.roll[0], s.ref_roll);
  const auto [lo, hi] = value_range({&er, &ep, &rr});
  const Panel p{{left, 40 + 2 * 340, W - left - right, 270}, t0, t1, lo, hi};
  draw_axes(img, p, "error (deg): Kalman roll blue, Kalman pitch green, raw roll orange dots", true);
  draw_series(img, p, s.t, er, kalman, false);
  draw_series(img, p, s.t, ep, {0, 160, 0}, false);
  draw_series(img, p, s.t, rr, raw, true);
  cv::putText(img, "time (s)", {W / 2 - 30, H - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.55, ink, 1, cv::LINE_AA);
  bool written = false;
  try {
    written = cv::imwrite(path, img);
  } catch (const cv::Exception& e) { throw Error(path + ": cannot write the plot (" + e.err + "; give a .png path)"); }
  if (!written) throw Error(path + ": cannot write the plot");
}

// The prediction rows matched to reference rows (by frame, else the nearest t_s within 20 ms),
// replayed through a Kalman and a Gaussian tracker.
struct Columns {
  int frame, t, has, roll, pitch, roll_written, pitch_written;
};

Columns prediction_columns(const CsvTable& p) {
  Columns c{p.column("frame"),         p.column("t_s"),      p.column("has_horizon"), p.column("roll_raw_deg"),
            p.column("pitch_raw_deg"), p.column("roll_deg"), p.column("pitch_deg")};
  if (c.roll < 0) {
    c.roll = c.roll_written;
    c.pitch = c.pitch_written;
  }
  if (c.roll < 0 || c.pitch < 0)
    throw Error(p.path + ": no roll_deg/pitch_deg columns (expected horizon detect output)");
  return c;
}

class ReferenceIndex {
 public:
  explicit ReferenceIndex(const CsvTable& r) : frame_(r.column("frame")), t_(r.column("t_s")) {
    for (size_t i = 0; i < r.rows.size(); ++i) {
      if (frame_ >= 0) by_frame_[frame_index(r, i, frame_)] = i;
      if (t_ >= 0) by_t_.emplace_back(num(r, i, t_), i);
    }
    std::sort(by_t_.begin(), by_t_.end());
  }
  // The reference row for a prediction row, −1 when none matches.
  long match(long frame, double t) const {
    if (t_ < 0 && frame_ >= 0) {
      auto it = by_frame_.find(frame);
      return it != by_frame_.end() ? long(it->second) : -1;
    }
    if (by_t_.empty()) return -1;
    auto it = std::lower_bound(by_t_.begin(), by_t_.end(), std::make_pair(t, size_t(0)));
    double best = 1e9;
    long ri = -1;
    for (auto j : {it, it == by_t_.begin() ? it : it - 1})
      if (j != by_t_.end() && std::fabs(j->first - t) < best) {
        best = std::fabs(j->first - t);
        ri = long(j->second);
      }
    return best > 0.02 ? -1 : ri;
  }

 private:
  int frame_, t_;
  std::map<long, size_t> by_frame_;
  std::vector<std::pair<double, size_t>> by_t_;
};

Series match_and_filter(const CompareArgs& a, const CsvTable& p, const CsvTable& r, const TrackerParams& kp,
                        const TrackerParams& gp) {
  const Columns c = prediction_columns(p);
  const int r_roll = r.column("roll_deg"), r_pitch = r.column("pitch_deg");
  if (r_roll < 0 || r_pitch < 0) throw Error(a.ref + ": no roll_deg/pitch_deg columns");
  const ReferenceIndex ref(r);
  Tracker kal(kp), gau(gp);
  Series s;
  s.filtered = p.column("roll_raw_deg") >= 0;
  double last_t = -1e300;
  for (size_t i = 0; i < p.rows.size(); ++i) {
    const long frame = c.frame >= 0 ? frame_index(p, i, c.frame) : -1;
    double t = c.t >= 0 ? num(p, i, c.t) : std::nan("");
    if (!std::isfinite(t) && a.fps > 0 && frame >= 0) t = frame / a.fps;
    if (!std::isfinite(t)) throw Error(a.pred + ": rows need t_s (or give --fps)");
    // The filters run in time order: a row before its predecessor would be filtered backwards.
    if (t < last_t)
      throw Error(a.pred + ": line " + std::to_string(p.line[i]) + " (t_s " + std::to_string(t) +
                  ") goes back in time; sort the rows by t_s");
    last_t = t;
    const long ri = ref.match(frame, t);
    if (ri < 0) continue;
    const bool has = c.has < 0 || num(p, i, c.has) == 1;
    std::optional<Attitude> z;
    if (has && std::isfinite(num(p, i, c.roll))) z = Attitude{num(p, i, c.roll), num(p, i, c.pitch)};
    if (z && !(std::fabs(z->pitch_deg) <= 90 && std::fabs(z->roll_deg) <= 360))
      throw Error(a.pred + ": line " + std::to_string(p.line[i]) + ": roll " + p.cell(i, c.roll) + ", pitch " +
                  p.cell(i, c.pitch) + " is not an attitude (roll within ±360°, pitch within ±90°)");
    const TrackerOutput ko = kal.update(t, z), go = gau.update(t, z);
    s.t.push_back(t);
    s.ref_roll.push_back(num(r, size_t(ri), r_roll));
    s.ref_pitch.push_back(num(r, size_t(ri), r_pitch));
    s.roll[0].push_back(z ? z->roll_deg : std::nan(""));
    s.pitch[0].push_back(z ? z->pitch_deg : std::nan(""));
    s.roll[1].push_back(ko.has_attitude ? ko.attitude.roll_deg : std::nan(""));
    s.pitch[1].push_back(ko.has_attitude ? ko.attitude.pitch_deg : std::nan(""));
    s.roll[2].push_back(go.has_attitude ? go.attitude.roll_deg : std::nan(""));
    s.pitch[2].push_back(go.has_attitude ? go.attitude.pitch_deg : std::nan(""));
    s.roll[3].push_back(num(p, i, c.roll_written));
    s.pitch[3].push_back(num(p, i, c.pitch_written));
    s.roll_sigma_written.push_back(num(p, i, p.column("roll_sigma_deg")));
    s.pitch_sigma_written.push_back(num(p, i, p.column("pitch_sigma_deg")));
    s.has.push_back(has);
  }
  if (s.t.empty()) throw Error(a.pred + " and " + a.ref + ": no rows match (by frame or by t_s)");
  return s;
}

}  // namespace

Series read_series(const CompareArgs& a, const TrackerParams& kalman, const TrackerParams& gaussian) {
  const CsvTable p = read_csv(a.pred, "prediction table"), r = read_csv(a.ref, "reference table");
  return match_and_filter(a, p, r, kalman, gaussian);
}

std::array<double, 2> print_error_table(const Series& s) {
  std::printf(
      "| Attitude | Mean of raw error (°) | Variance of raw error (°²) | Mean of Kalman error (°) | "
      "Variance of Kalman error (°²) | Mean of Gaussian error (°) | Variance of Gaussian error (°²) | frames "
      "raw/Kalman/Gaussian |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::array<double, 2> raw_sigma{0, 0};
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
    raw_sigma[size_t(angle)] = std::sqrt(var[0]);
    std::printf("| %s | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %d/%d/%d |\n", angle == 0 ? "Roll" : "Pitch", mean[0],
                var[0], mean[1], var[1], mean[2], var[2], n[0], n[1], n[2]);
  }
  return raw_sigma;
}

namespace {
// A filtered prediction file's own roll_deg/pitch_deg against the reference.
void print_as_written(const Series& s, const std::string& pred) {
  double mr, vr, mp, vp, gap_max = 0;
  int nr, np, without = 0, gap_n = 0;
  std::vector<double> er, ep;
  for (size_t i = 0; i < s.t.size(); ++i) {
    er.push_back(wrap_deg_180(s.roll[3][i] - s.ref_roll[i]));
    ep.push_back(s.pitch[3][i] - s.ref_pitch[i]);
    if (!std::isfinite(s.roll[3][i]))
      ++without;
    else if (!s.has[i]) {
      ++gap_n;
      gap_max = std::max({gap_max, std::fabs(er.back()), std::fabs(ep.back())});
    }
  }
  stats(er, mr, vr, nr);
  stats(ep, mp, vp, np);
  std::printf(
      "as written in %s (roll_deg, pitch_deg): roll mean %.4f° var %.4g°², pitch mean %.4f° var %.4g°²; "
      "%d frames without attitude; %d frames without horizon, max error there %.3f°\n",
      pred.c_str(), mr, vr, mp, vp, without, gap_n, gap_max);
}

// The error variance per angle of the raw detections replayed through a tracker.
std::array<double, 2> replay_variance(const Series& s, const TrackerParams& tp) {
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
  std::array<double, 2> var{};
  for (int angle = 0; angle < 2; ++angle) {
    double m;
    int n;
    stats(e[angle], m, var[size_t(angle)], n);
    if (n == 0) var[size_t(angle)] = 1e300;
  }
  return var;
}

// How honest a 1σ is: the fraction of errors within 1σ and 2σ, and the normalised estimation
// error squared, mean(e²/σ²) (1 for an honest σ of one angle).
struct Honesty {
  double within1 = 0, within2 = 0, nees = 0;
  int n = 0;
};
Honesty honesty(const std::vector<double>& error, const std::vector<double>& sigma) {
  Honesty h;
  for (size_t i = 0; i < error.size(); ++i) {
    if (!std::isfinite(error[i]) || !(sigma[i] > 0)) continue;
    const double u = std::fabs(error[i]) / sigma[i];
    h.within1 += u <= 1;
    h.within2 += u <= 2;
    h.nees += u * u;
    ++h.n;
  }
  if (h.n > 0) h.within1 /= h.n, h.within2 /= h.n, h.nees /= h.n;
  return h;
}

// One replay of the raw detections for the noise-model table: errors against the reference
// (less the raw mean error, a bias of the detector no filter σ can hold), the filter's 1σ, and
// what it adds to the raw measurement on average.
struct Replay {
  std::vector<double> error[2], sigma[2];
  double adds[2] = {0, 0};
};
Replay replay(const Series& s, const TrackerParams& tp, const double raw_mean[2]) {
  Tracker tr(tp);
  Replay r;
  int n = 0;
  for (size_t i = 0; i < s.t.size(); ++i) {
    std::optional<Attitude> z;
    if (std::isfinite(s.roll[0][i])) z = Attitude{s.roll[0][i], s.pitch[0][i]};
    const TrackerOutput o = tr.update(s.t[i], z);
    const double est[2] = {o.has_attitude ? o.attitude.roll_deg : std::nan(""),
                           o.has_attitude ? o.attitude.pitch_deg : std::nan("")};
    for (int a = 0; a < 2; ++a) {
      const double ref = a == 0 ? s.ref_roll[i] : s.ref_pitch[i];
      r.error[a].push_back(wrap_deg_180(est[a] - ref) - raw_mean[a]);
      r.sigma[a].push_back(a == 0 ? o.roll_sigma_deg : o.pitch_sigma_deg);
    }
    if (z && o.has_attitude) {
      r.adds[0] += wrap_deg_180(est[0] - z->roll_deg);
      r.adds[1] += est[1] - z->pitch_deg;
      ++n;
    }
  }
  for (double& x : r.adds) x /= std::max(1, n);
  return r;
}

// Issue "attitude over time that never hurts": the Kalman filter with the noise learned from the
// run beside the one with fixed figures, and whether each one's 1σ is honest.
void print_noise_models(const Series& s, const TrackerParams& kp) {
  double raw_mean[2], raw_var[2];
  for (int a = 0; a < 2; ++a) {
    std::vector<double> e;
    for (size_t i = 0; i < s.t.size(); ++i)
      e.push_back(a == 0 ? wrap_deg_180(s.roll[0][i] - s.ref_roll[i]) : s.pitch[0][i] - s.ref_pitch[i]);
    int n;
    stats(e, raw_mean[a], raw_var[a], n);
  }
  TrackerParams ad = kp, fx = kp;
  ad.kalman.noise = NoiseModel::kAdaptive;
  fx.kalman.noise = NoiseModel::kFixed;
  const Replay r[2] = {replay(s, ad, raw_mean), replay(s, fx, raw_mean)};
  std::printf(
      "\n| Attitude | Raw var (°²) | Adaptive var (°²) | Adaptive/raw | Fixed var (°²) | Fixed/raw | "
      "Adaptive adds (°) | Fixed adds (°) |\n|---|---|---|---|---|---|---|---|\n");
  for (int a = 0; a < 2; ++a) {
    double m[2], v[2];
    int n;
    for (int k = 0; k < 2; ++k) stats(r[k].error[a], m[k], v[k], n);
    std::printf("| %s | %.4g | %.4g | %.3f | %.4g | %.3f | %+.4f | %+.4f |\n", a == 0 ? "Roll" : "Pitch", raw_var[a],
                v[0], v[0] / raw_var[a], v[1], v[1] / raw_var[a], r[0].adds[a], r[1].adds[a]);
  }
  std::printf("\n| Attitude | 1σ of | within 1σ | within 2σ | NEES | frames |\n|---|---|---|---|---|---|\n");
  for (int a = 0; a < 2; ++a) {
    std::vector<double> written_error;
    for (size_t i = 0; i < s.t.size(); ++i)
      written_error.push_back(a == 0 ? wrap_deg_180(s.roll[3][i] - s.ref_roll[i]) - raw_mean[0]
                                     : s.pitch[3][i] - s.ref_pitch[i] - raw_mean[1]);
    const Honesty h[3] = {honesty(r[0].error[a], r[0].sigma[a]), honesty(r[1].error[a], r[1].sigma[a]),
                          honesty(written_error, a == 0 ? s.roll_sigma_written : s.pitch_sigma_written)};
    const char* of[3] = {"adaptive", "fixed", "the file"};
    for (int k = 0; k < 3; ++k)
      if (h[k].n > 0)
        std::printf("| %s | %s | %.0f %% | %.0f %% | %.2f | %d |\n", a == 0 ? "Roll" : "Pitch", of[k],
                    100 * h[k].within1, 100 * h[k].within2, h[k].nees, h[k].n);
  }
  std::printf("(errors less the raw mean error, roll %+.4f°, pitch %+.4f°: a bias of the detector no σ holds)\n",
              raw_mean[0], raw_mean[1]);
}

// Per angle, the value among `values` (set on both angles by `set`) with the least variance.
template <typename Set>
void sweep(const Series& s, const TrackerParams& base, const std::vector<double>& values, const Set& set,
           double best[2], double best_var[2]) {
  best_var[0] = best_var[1] = 1e300;
  for (const double value : values) {
    TrackerParams tp = base;
    set(tp.kalman, value);
    const std::array<double, 2> v = replay_variance(s, tp);
    for (int angle = 0; angle < 2; ++angle)
      if (v[size_t(angle)] < best_var[angle]) {
        best_var[angle] = v[size_t(angle)];
        best[angle] = value;
      }
  }
}

// The process noise and the initial-acceleration prior from the same offline statistics: the raw
// detections replayed through the Kalman filter with the measured σ, first for q on a log grid
// (10² … 10⁶ deg²/s⁵, four per decade), then at that q for the prior σ of the initial
// acceleration (3 … 3000 °/s²); per angle, the value with the smallest error variance. Choose
// them on one flight and use them on others (scripts/flight_table.sh does), not on the flight
// they were chosen on.
void print_noise_choice(const Series& s, const TrackerParams& kp, const std::array<double, 2>& raw_sigma) {
  if (!std::isfinite(raw_sigma[0]) || !std::isfinite(raw_sigma[1]) || raw_sigma[0] > 90 || raw_sigma[1] > 90) {
    std::printf("no noise figures: the raw errors have no finite sigma under 90° (see the table above)\n");
    return;
  }
  TrackerParams replay = kp;
  replay.kalman.roll_meas_sigma_deg = std::max(raw_sigma[0], 1e-3);
  replay.kalman.pitch_meas_sigma_deg = std::max(raw_sigma[1], 1e-3);
  std::vector<double> q_grid;
  for (int step = 0; step <= 16; ++step) q_grid.push_back(std::pow(10.0, 2.0 + step / 4.0));
  double best_q[2] = {0, 0}, best_var[2];
  sweep(
      s, replay, q_grid, [](KalmanParams& k, double q) { k.roll_jerk_psd = k.pitch_jerk_psd = q; }, best_q, best_var);
  std::printf(
      "process noise with the least Kalman error variance on this run (at the raw sigma): "
      "--jerk-psd-roll %.3g --jerk-psd-pitch %.3g (variance %.4f, %.4f deg²)\n",
      best_q[0], best_q[1], best_var[0], best_var[1]);
  replay.kalman.roll_jerk_psd = best_q[0];
  replay.kalman.pitch_jerk_psd = best_q[1];
  double best_accel[2] = {0, 0}, best_accel_var[2];
  sweep(
      s, replay, {3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0},
      [](KalmanParams& k, double sigma) { k.roll_init_accel_sigma_deg_s2 = k.pitch_init_accel_sigma_deg_s2 = sigma; },
      best_accel, best_accel_var);
  std::printf(
      "initial acceleration prior with the least variance at that process noise: "
      "--init-accel-sigma-roll %.3g --init-accel-sigma-pitch %.3g (variance %.4f, %.4f deg²)\n",
      best_accel[0], best_accel[1], best_accel_var[0], best_accel_var[1]);
}

int run_compare(const CompareArgs& a) {
  if (!a.plot.empty() && !cv::haveImageWriter(a.plot))
    throw Error(a.plot + ": --plot needs an image file OpenCV can write, such as plot.png");
  TrackerParams kp, gp;
  kp.filter = Filter::kKalman;
  gp.filter = Filter::kGaussian;
  kp.kalman = a.kalman;
  gp.kalman.roll_meas_sigma_deg = a.kalman.roll_meas_sigma_deg;
  gp.kalman.pitch_meas_sigma_deg = a.kalman.pitch_meas_sigma_deg;
  const Series s = read_series(a, kp, gp);
  std::printf("horizon compare %s against %s (%zu matched frames)\n", a.pred.c_str(), a.ref.c_str(), s.t.size());
  const std::array<double, 2> raw_sigma = print_error_table(s);
  if (s.filtered) print_as_written(s, a.pred);  // the file was filtered: its own columns too
  std::printf(
      "raw error sigma: roll %.4f°, pitch %.4f° (the Kalman measurement noise: --meas-sigma-roll/--meas-sigma-pitch)\n",
      raw_sigma[0], raw_sigma[1]);
  print_noise_models(s, kp);
  print_noise_choice(s, kp, raw_sigma);
  if (!a.plot.empty()) {
    plot(s, a.plot);
    std::printf("plot: %s\n", a.plot.c_str());
  }
  return 0;
}
}  // namespace

Runner add_compare(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* c =
      app.add_subcommand("compare", "Raw, Kalman and Gaussian errors against a reference attitude (Table I, Fig. 13)");
  c->add_option("pred", a->pred, "horizon detect output (CSV)")->required();
  c->add_option("reference", a->ref, "Reference attitude CSV with roll_deg,pitch_deg and frame or t_s (e.g. truth.csv)")
      ->required();
  c->add_option("--plot", a->plot, "Write a PNG plot of the three against the reference, with their errors");
  c->add_option("--fps", a->fps, "Frame rate when the prediction has no t_s")->check(CLI::Range(0.0, 10000.0));
  add_kalman_options(c, a->kalman, "");
  return [a] { return run_compare(*a); };
}

}  // namespace horizon::cli
