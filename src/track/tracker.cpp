#include "horizon/tracker.hpp"

#include "track/gaussian.hpp"
#include "track/gyro_ekf.hpp"
#include "track/kalman.hpp"
#include "track/noise_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace horizon {

namespace {
constexpr double kMaxCoastS = 0.1;  // without a gyro, the prediction stands in for at most this long
}  // namespace

void GateParams::validate() const {
  if (!(base_deg > 0 && max_roll_rate_deg_s > 0 && max_pitch_rate_deg_s > 0))
    throw Error("gate: base_deg and the maximum rates must be > 0");
  if (reinit_after < 1) throw Error("gate: reinit_after must be >= 1");
}
void KalmanParams::validate() const {
  // Physical bounds: a horizon measured to within 90°, jerk spectral densities below 1e12 deg²/s⁵
  // (a 1 s manoeuvre of 10⁶ deg/s³), priors within 10⁶ deg/s and deg/s².
  if (!(roll_meas_sigma_deg > 0 && roll_meas_sigma_deg <= 90 && pitch_meas_sigma_deg > 0 && pitch_meas_sigma_deg <= 90))
    throw Error("kalman: measurement sigmas must be in (0, 90] degrees");
  if (!(roll_jerk_psd > 0 && roll_jerk_psd <= 1e12 && pitch_jerk_psd > 0 && pitch_jerk_psd <= 1e12))
    throw Error("kalman: process noise (jerk PSD) must be in (0, 1e12] deg²/s⁵");
  if (!(init_rate_sigma_deg_s <= 1e6 && roll_init_accel_sigma_deg_s2 <= 1e6 && pitch_init_accel_sigma_deg_s2 <= 1e6))
    throw Error("kalman: initial rate and acceleration sigmas must be <= 1e6");
  if (init_measurements < 1 || init_measurements > 30) throw Error("kalman: init_measurements must be in [1, 30]");
  if (!(init_rate_sigma_deg_s >= 0 && roll_init_accel_sigma_deg_s2 >= 0 && pitch_init_accel_sigma_deg_s2 >= 0))
    throw Error("kalman: initial rate and acceleration sigmas must be >= 0 (0 = no prior)");
  if (init_measurements < 3 &&
      (init_rate_sigma_deg_s == 0 || roll_init_accel_sigma_deg_s2 == 0 || pitch_init_accel_sigma_deg_s2 == 0))
    throw Error("kalman: without a rate and acceleration prior the initial quadratic needs init_measurements >= 3");
  if (!(noise_window_s >= 0.5 && noise_window_s <= 600)) throw Error("kalman: noise_window_s must be in [0.5, 600] s");
}
void GaussianParams::validate() const {
  if (window < 1) throw Error("gaussian: window must be >= 1");
  if (!(sigma > 0)) throw Error("gaussian: sigma must be > 0");
}
std::vector<double> GaussianParams::coefficients() const { return track::GaussianWindow::coefficients(window, sigma); }
void GyroParams::validate() const {
  if (!(rate_noise_deg_s > 0 && rate_noise_deg_s <= 1e3 && bias_walk_deg_s_sqrt_s > 0 &&
        bias_walk_deg_s_sqrt_s <= 1e3 && initial_bias_sigma_deg_s > 0 && initial_bias_sigma_deg_s <= 1e3))
    throw Error("gyro: noise figures must be in (0, 1000]");
  if (!(max_hold_s > 0 && max_hold_s <= 10)) throw Error("gyro: max_hold_s must be in (0, 10] s");
  if (!(max_rate_rad_s > 0 && max_rate_rad_s <= 1e3)) throw Error("gyro: max_rate_rad_s must be in (0, 1000]");
}
const char* noise_model_name(NoiseModel m) {
  switch (m) {
    case NoiseModel::kAdaptive: return "adaptive";
    case NoiseModel::kFixed: return "fixed";
  }
  return "unknown";
}

const char* filter_name(Filter f) {
  switch (f) {
    case Filter::kNone: return "none";
    case Filter::kGaussian: return "gaussian";
    case Filter::kKalman: return "kalman";
  }
  return "unknown";
}

void TrackerParams::validate() const {
  gate.validate();
  kalman.validate();
  gaussian.validate();
  gyro.validate();
  if (!std::isfinite(min_altitude_m)) throw Error("tracker: min_altitude_m must be finite");
}

namespace {
// The output contract: roll in (−180, 180], pitch in [−90, 90]. A constant-jerk prediction can
// run past ±90° in pitch (a climb extrapolated), where the attitude is held at the pole.
Attitude bounded(const Attitude& a) { return {wrap_deg_180(a.roll_deg), std::clamp(a.pitch_deg, -90.0, 90.0)}; }
}  // namespace

struct Tracker::Impl {
  TrackerParams p;
  track::AngleKalman kroll, kpitch;
  track::GaussianWindow groll, gpitch;
  track::GyroEkf ekf;
  // The measurements' noise, learned whatever the noise model: it sets the filters' noise when
  // adaptive, and the σ reported for filter "none" and the Gaussian window.
  track::NoiseEstimator nroll, npitch;
  std::vector<ImuSample> imu;  // pending samples, time order
  size_t imu_next = 0;
  bool have_imu = false;
  bool gyro_stale = false;  // no gyro sample within max_hold_s before the current frame
  int rejections = 0;
  double last_used_t = -1;

  explicit Impl(TrackerParams params)
      : p(std::move(params)),
        kroll(p.kalman.roll_meas_sigma_deg, p.kalman.roll_jerk_psd, p.kalman.init_measurements, true,
              p.kalman.init_rate_sigma_deg_s, p.kalman.roll_init_accel_sigma_deg_s2),
        kpitch(p.kalman.pitch_meas_sigma_deg, p.kalman.pitch_jerk_psd, p.kalman.init_measurements, false,
               p.kalman.init_rate_sigma_deg_s, p.kalman.pitch_init_accel_sigma_deg_s2),
        groll(p.gaussian.window, p.gaussian.sigma, true),
        gpitch(p.gaussian.window, p.gaussian.sigma, false),
        ekf({p.gyro.rate_noise_deg_s * kRadPerDeg, p.gyro.bias_walk_deg_s_sqrt_s * kRadPerDeg,
             p.gyro.initial_bias_sigma_deg_s * kRadPerDeg, p.kalman.roll_meas_sigma_deg * kRadPerDeg,
             p.kalman.pitch_meas_sigma_deg * kRadPerDeg}),
        nroll(noise_params(p.kalman), true, p.kalman.roll_meas_sigma_deg),
        npitch(noise_params(p.kalman), false, p.kalman.pitch_meas_sigma_deg) {}

  // A weighted mean of white measurements has σ times the root of the squared weights.
  static double noise_gain(const GaussianParams& g) {
    double s2 = 0;
    for (double w : track::GaussianWindow::coefficients(g.window, g.sigma)) s2 += w * w;
    return std::sqrt(s2);
  }
  const double gaussian_noise_gain = noise_gain(p.gaussian);

  static track::NoiseEstimatorParams noise_params(const KalmanParams& k) {
    track::NoiseEstimatorParams n;
    n.window_s = k.noise_window_s;
    return n;
  }

  // Adaptive: the learned noise into the filters before this frame's step.
  void apply_learned_noise() {
    if (p.kalman.noise != NoiseModel::kAdaptive) return;
    kroll.set_noise(nroll.meas_var(), nroll.jerk_psd());
    kpitch.set_noise(npitch.meas_var(), npitch.jerk_psd());
    // The gyro filter weighs the camera by the best estimate so far (its start: the figures given):
    // at a floor σ its bias states would take the camera's noise for gyro bias.
    const std::optional<double> vroll = nroll.provisional_meas_var(), vpitch = npitch.provisional_meas_var();
    ekf.set_meas_sigma(std::sqrt(vroll.value_or(nroll.estimated_meas_var())) * kRadPerDeg,
                       std::sqrt(vpitch.value_or(npitch.estimated_meas_var())) * kRadPerDeg);
    gyro_weighs_camera = vroll && vpitch;
  }
  // The gyro filter has a measurement σ to weigh the camera by (adaptive: a provisional one).
  bool gyro_weighs_camera = true;

  // Gyro propagation up to t_s: between two samples the rate is their mean (the trapezoid rule;
  // a held rate lags a turbulent roll by half a sample's change), after the last one its rate is
  // held, each for at most GyroParams::max_hold_s. A longer gap between samples restarts the gyro filter (from the
  // camera, at the next measurement); no sample within max_hold_s before t_s leaves the gyro
  // stale for this frame.
  void propagate_gyro(double t_s) {
    const double hold = p.gyro.max_hold_s;
    while (imu_next < imu.size() && imu[imu_next].t_s <= t_s) {
      const ImuSample& s = imu[imu_next];
      if (ekf.initialised() && s.t_s > ekf.time_s() && imu_next > 0) {
        const ImuSample& prev = imu[imu_next - 1];
        if (s.t_s - prev.t_s > hold || ekf.time_s() < prev.t_s - 1e-9)
          ekf.reset();
        else  // the rate over the interval: the mean of its two samples (trapezoid, not a held rate)
          ekf.predict(s.t_s, {0.5 * (prev.gx_rad_s + s.gx_rad_s), 0.5 * (prev.gy_rad_s + s.gy_rad_s),
                              0.5 * (prev.gz_rad_s + s.gz_rad_s)});
      }
      ++imu_next;
    }
    gyro_stale = imu_next == 0 || t_s - imu[imu_next - 1].t_s > hold;
    if (gyro_stale) {
      ekf.reset();
    } else if (ekf.initialised() && t_s > ekf.time_s()) {
      const ImuSample& last = imu[imu_next - 1];
      ekf.predict(t_s, {last.gx_rad_s, last.gy_rad_s, last.gz_rad_s});
    }
  }
  bool gyro_live() const { return have_imu && !gyro_stale && ekf.initialised(); }

  std::optional<Attitude> prediction(double t_s) const {
    if (gyro_live())
      return bounded({ekf.roll_rad() * kDegPerRad, ekf.pitch_rad() * kDegPerRad});  // at the last propagation
    if (!kroll.initialised() || last_used_t < 0 || t_s - last_used_t > kMaxCoastS) return std::nullopt;
    return bounded({kroll.predicted_deg(t_s), kpitch.predicted_deg(t_s)});
  }

  void reinitialise() {
    kroll.reset();
    kpitch.reset();
    groll.clear();
    gpitch.clear();
    ekf.reset();
    rejections = 0;
  }

  void use(double t_s, const Attitude& z) {
    if (have_imu && !gyro_stale) {
      if (!ekf.initialised())
        ekf.initialise(t_s, z.roll_deg * kRadPerDeg, z.pitch_deg * kRadPerDeg);
      else
        ekf.update(z.roll_deg * kRadPerDeg, z.pitch_deg * kRadPerDeg);
    }
    kroll.update(t_s, z.roll_deg);
    kpitch.update(t_s, z.pitch_deg);
    groll.push(z.roll_deg);
    gpitch.push(z.pitch_deg);
    nroll.add(t_s, z.roll_deg);
    npitch.add(t_s, z.pitch_deg);
    last_used_t = t_s;
  }

  // Adaptive noise not learned yet (the first frames of a flight): the measurements pass
  // through, ungated; the filters follow them, so that they hold a state when it is learned.
  bool learning() const { return p.kalman.noise == NoiseModel::kAdaptive && !(nroll.learned() && npitch.learned()); }
  bool learning_frame = true;  // learning() when the current frame began

  // 2. Altitude gate (IV-A): below the threshold the ground clutter makes detections unreliable.
  // 3. Consistency gate: the jump from the prediction must fit the expected motion. Returns the
  // measurement to use, if any.
  std::optional<Attitude> gate(double t_s, const std::optional<Attitude>& measurement, double altitude_m,
                               TrackerOutput& out) {
    const std::optional<Attitude> pred = prediction(t_s);
    std::optional<Attitude> z = measurement;
    if (z && altitude_m >= 0 && altitude_m < p.min_altitude_m) {
      z.reset();
      out.note = "below the altitude gate";
    }
    if (z && pred && last_used_t >= 0 && !learning_frame) {
      const double dt = std::max(0.0, t_s - last_used_t);
      const double droll = std::fabs(wrap_deg_180(z->roll_deg - pred->roll_deg));
      const double dpitch = std::fabs(z->pitch_deg - pred->pitch_deg);
      const bool ok = droll <= p.gate.base_deg + p.gate.max_roll_rate_deg_s * dt &&
                      dpitch <= p.gate.base_deg + p.gate.max_pitch_rate_deg_s * dt;
      if (ok) {
        rejections = 0;
      } else if (++rejections >= p.gate.reinit_after) {
        reinitialise();
        out.reinitialised = true;  // this measurement restarts the track
      } else {
        out.gated = true;
        out.note = "gated: too far from the prediction";
        z.reset();
      }
    }
    if (z && !pred && kroll.initialised()) {
      reinitialise();  // the coast ran out: the old state says nothing about this frame
      out.reinitialised = true;
    }
    return z;
  }

  // 5. The chosen filter's attitude for this frame.
  void output(double t_s, const std::optional<Attitude>& measurement, const std::optional<Attitude>& z,
              TrackerOutput& out) const {
    if (p.filter == Filter::kNone) {
      if (measurement && !out.gated && out.note.empty()) {
        out.has_attitude = true;
        out.attitude = *measurement;
      }
    } else if (p.filter == Filter::kGaussian) {
      if (out.measurement_used && !groll.empty()) {
        out.has_attitude = true;
        out.attitude = {groll.value_deg(), gpitch.value_deg()};
      }
    } else if (gyro_live() && (gyro_weighs_camera || !out.measurement_used)) {
      // Until the camera's noise has a first estimate the gyro filter weighs it by a guess, with
      // its bias states unknown: the measurement is the better attitude until then.
      out.has_attitude = true;
      out.gyro_used = true;
      out.attitude = {wrap_deg_180(ekf.roll_rad() * kDegPerRad), ekf.pitch_rad() * kDegPerRad};
    } else if (out.measurement_used && (learning_frame || !kroll.initialised())) {
      out.has_attitude = true;  // still learning or initialising: the measurement itself
      out.attitude = *z;
    } else if (kroll.initialised() && (out.measurement_used || (out.gated && t_s - last_used_t <= kMaxCoastS))) {
      out.has_attitude = true;  // no horizon, no attitude (but a gated frame keeps the prediction)
      out.attitude = {kroll.predicted_deg(t_s), kpitch.predicted_deg(t_s)};
    }
  }

  // The 1σ of the output (TrackerOutput::roll_sigma_deg), by the filter that gave it.
  void set_sigma(double t_s, TrackerOutput& out) const {
    out.roll_meas_sigma_deg = std::sqrt(nroll.estimated_meas_var());
    out.pitch_meas_sigma_deg = std::sqrt(npitch.estimated_meas_var());
    if (!out.has_attitude) return;
    if (out.gyro_used) {
      out.roll_sigma_deg = ekf.roll_sigma_rad() * kDegPerRad;
      out.pitch_sigma_deg = ekf.pitch_sigma_rad() * kDegPerRad;
    } else if (learning_frame && p.filter == Filter::kKalman) {  // the measurement passed through
      out.roll_sigma_deg = out.roll_meas_sigma_deg;
      out.pitch_sigma_deg = out.pitch_meas_sigma_deg;
    } else if (p.filter == Filter::kKalman && kroll.initialised()) {
      out.roll_sigma_deg = kroll.predicted_sigma_deg(t_s);
      out.pitch_sigma_deg = kpitch.predicted_sigma_deg(t_s);
    } else {
      const double gain = p.filter == Filter::kGaussian ? gaussian_noise_gain : 1.0;
      out.roll_sigma_deg = gain * out.roll_meas_sigma_deg;
      out.pitch_sigma_deg = gain * out.pitch_meas_sigma_deg;
    }
  }
};

Tracker::Tracker(TrackerParams params) {
  params.validate();
  impl_ = std::make_unique<Impl>(std::move(params));
}
Tracker::~Tracker() = default;

void Tracker::add_imu(const std::vector<ImuSample>& s) {
  const double max_rate = impl_->p.gyro.max_rate_rad_s;
  for (const auto& x : s) {
    if (!std::isfinite(x.t_s) || !std::isfinite(x.gx_rad_s) || !std::isfinite(x.gy_rad_s) || !std::isfinite(x.gz_rad_s))
      throw Error("tracker: an IMU sample is not finite");
    if (std::max({std::fabs(x.gx_rad_s), std::fabs(x.gy_rad_s), std::fabs(x.gz_rad_s)}) > max_rate)
      throw Error("tracker: a gyro rate above " + std::to_string(max_rate) + " rad/s at t = " + std::to_string(x.t_s) +
                  " s (rates must be in rad/s)");
    if (!impl_->imu.empty() && x.t_s < impl_->imu.back().t_s) throw Error("tracker: IMU samples must be in time order");
    impl_->imu.push_back(x);
  }
  impl_->have_imu = !impl_->imu.empty();
}

bool Tracker::has_gyro() const { return impl_->have_imu; }
std::array<double, 3> Tracker::gyro_bias_deg_s() const {
  const cv::Vec3d b = impl_->ekf.bias_rad_s() * kDegPerRad;
  return {b[0], b[1], b[2]};
}

std::optional<Attitude> Tracker::predict(double t_s) const { return impl_->prediction(t_s); }

TrackerOutput Tracker::update(double t_s, const std::optional<Attitude>& measurement, double altitude_m) {
  Impl& m = *impl_;
  if (!std::isfinite(t_s)) throw Error("tracker: a frame time must be finite");
  if (measurement && !(std::isfinite(measurement->roll_deg) && std::fabs(measurement->pitch_deg) <= 90))
    throw Error("tracker: a measured attitude must be finite, its pitch in [-90, 90] degrees");
  TrackerOutput out;
  m.learning_frame = m.learning();  // this frame's phase, whatever its measurement teaches
  m.apply_learned_noise();
  // 1. Propagate to this frame's time.
  if (m.have_imu) m.propagate_gyro(t_s);
  out.gyro_live = m.have_imu && !m.gyro_stale;
  m.kroll.predict_to(t_s);
  m.kpitch.predict_to(t_s);
  // 2, 3. The gates; 4. the filters' update.
  const std::optional<Attitude> z = m.gate(t_s, measurement, altitude_m, out);
  if (z) {
    m.use(t_s, *z);
    out.measurement_used = true;
  } else {
    m.nroll.break_run();  // the next differences start after this frame
    m.npitch.break_run();
  }
  // 5. The output of the chosen filter.
  m.output(t_s, measurement, z, out);
  if (out.has_attitude) out.attitude = bounded(out.attitude);
  m.set_sigma(t_s, out);
  return out;
}

}  // namespace horizon
