#include "horizon/tracker.hpp"

#include "track/gaussian.hpp"
#include "track/gyro_ekf.hpp"
#include "track/kalman.hpp"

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
             p.kalman.pitch_meas_sigma_deg * kRadPerDeg}) {}

  // Gyro propagation up to t_s: each sample's rate is held until the next sample, for at most
  // GyroParams::max_hold_s. A longer gap between samples restarts the gyro filter (from the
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
        else
          ekf.predict(s.t_s, {prev.gx_rad_s, prev.gy_rad_s, prev.gz_rad_s});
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
    last_used_t = t_s;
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
  // 1. Propagate to this frame's time.
  if (m.have_imu) m.propagate_gyro(t_s);
  m.kroll.predict_to(t_s);
  m.kpitch.predict_to(t_s);
  const std::optional<Attitude> pred = m.prediction(t_s);

  // 2. Altitude gate (IV-A): below the threshold the ground clutter makes detections unreliable.
  std::optional<Attitude> z = measurement;
  if (z && altitude_m >= 0 && altitude_m < m.p.min_altitude_m) {
    z.reset();
    out.note = "below the altitude gate";
  }
  // 3. Consistency gate: the jump from the prediction must fit the expected motion.
  if (z && pred && m.last_used_t >= 0) {
    const double dt = std::max(0.0, t_s - m.last_used_t);
    const double droll = std::fabs(wrap_deg_180(z->roll_deg - pred->roll_deg));
    const double dpitch = std::fabs(z->pitch_deg - pred->pitch_deg);
    const bool ok = droll <= m.p.gate.base_deg + m.p.gate.max_roll_rate_deg_s * dt &&
                    dpitch <= m.p.gate.base_deg + m.p.gate.max_pitch_rate_deg_s * dt;
    if (!ok) {
      out.gated = true;
      if (++m.rejections >= m.p.gate.reinit_after) {
        m.reinitialise();
        out.reinitialised = true;
        out.gated = false;  // this measurement restarts the track
      } else {
        out.note = "gated: too far from the prediction";
        z.reset();
      }
    } else {
      m.rejections = 0;
    }
  }
  if (z && !pred && m.kroll.initialised()) {
    m.reinitialise();  // the coast ran out: the old state says nothing about this frame
    out.reinitialised = true;
  }
  if (z) {
    m.use(t_s, *z);
    out.measurement_used = true;
  }

  // 4. The output of the chosen filter.
  if (m.p.filter == Filter::kNone) {
    if (measurement && !out.gated && out.note.empty()) {
      out.has_attitude = true;
      out.attitude = *measurement;
    }
  } else if (m.p.filter == Filter::kGaussian) {
    if (out.measurement_used && !m.groll.empty()) {
      out.has_attitude = true;
      out.attitude = {m.groll.value_deg(), m.gpitch.value_deg()};
    }
  } else if (m.gyro_live()) {
    out.has_attitude = true;
    out.gyro_used = true;
    out.attitude = {wrap_deg_180(m.ekf.roll_rad() * kDegPerRad), m.ekf.pitch_rad() * kDegPerRad};
  } else if (m.kroll.initialised()) {
    if (out.measurement_used ||
        (out.gated &&
         t_s - m.last_used_t <= kMaxCoastS)) {  // no horizon, no attitude (but a gated frame keeps the prediction)
      out.has_attitude = true;
      out.attitude = {m.kroll.predicted_deg(t_s), m.kpitch.predicted_deg(t_s)};
    }
  } else if (out.measurement_used) {
    out.has_attitude = true;  // still initialising: the measurement itself
    out.attitude = *z;
  }
  if (out.has_attitude) out.attitude = bounded(out.attitude);
  return out;
}

}  // namespace horizon
