// Attitude over time: Gaussian coefficients, the Kalman filter, the gate, gyro fusion, wrap-around.
#include "horizon/attitude.hpp"
#include "horizon/sensor_log.hpp"
#include "horizon/sim.hpp"
#include "horizon/tracker.hpp"
#include "test_util.hpp"
#include "track/gaussian.hpp"
#include "track/gyro_ekf.hpp"
#include "track/kalman.hpp"
#include "track/noise_estimator.hpp"

#include <fstream>
#include <random>

using namespace horizon;

TEST(Gaussian, ThePapersTenCoefficients) {
  const std::vector<double> paper{0.0026, 0.0067, 0.0154, 0.0318, 0.0586, 0.0966, 0.1426, 0.1882, 0.2223, 0.2350};
  const auto c = GaussianParams{}.coefficients();
  ASSERT_EQ(c.size(), paper.size());
  double sum = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c[i], paper[i], 5e-5) << i;
    sum += c[i];
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(Gaussian, WindowAverageAndWrap) {
  track::GaussianWindow g(10, 3.0, true);
  for (int i = 0; i < 20; ++i) g.push(5.0);
  EXPECT_NEAR(g.value_deg(), 5.0, 1e-12);
  track::GaussianWindow w(10, 3.0, true);
  w.push(179.0);
  w.push(-179.0);  // across ±180°: the mean is near 180, not 0
  EXPECT_GT(std::fabs(w.value_deg()), 179.0);
}

TEST(Kalman, ConstantRateHasNoLagAndLessNoise) {
  // A constant-rate ramp with white noise σ = 1°: once settled, no lag (the model has a rate state)
  // and the error variance is well below the measurement's.
  track::AngleKalman k(1.0, 50.0, 3, false);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1.0);
  double se = 0, sm = 0, bias = 0;
  int cnt = 0;
  for (int i = 0; i < 600; ++i) {
    const double t = i / 30.0, truth = 20.0 * t;
    k.predict_to(t);
    const double z = truth + n(rng);
    k.update(t, z);
    if (i > 100) {
      const double e = k.angle_deg() - truth;
      se += e * e;
      sm += (z - truth) * (z - truth);
      bias += e;
      ++cnt;
    }
  }
  EXPECT_LT(std::fabs(bias / cnt), 0.1);
  EXPECT_LT(se / cnt, 0.5 * sm / cnt);
  EXPECT_NEAR(k.rate_deg_s(), 20.0, 1.0);
}

TEST(Kalman, PriorStartAndLeastSquaresStart) {
  // With a prior on rate and acceleration the state starts at the first measurement (angle = z,
  // σ = the measurement's; rate and acceleration 0 with the prior's σ). Without one, at the
  // least-squares quadratic through the first three: exact on a noiseless parabola.
  track::AngleKalman with_prior(0.5, 1e4, 1, false, 100.0, 30.0);
  with_prior.update(0.0, 12.0);
  ASSERT_TRUE(with_prior.initialised());
  EXPECT_DOUBLE_EQ(with_prior.angle_deg(), 12.0);
  EXPECT_DOUBLE_EQ(with_prior.rate_deg_s(), 0.0);
  EXPECT_NEAR(with_prior.angle_sigma_deg(), 0.5, 1e-12);
  // Ten noiseless frames of a 40 °/s ramp: the prior does not hold the rate back for long.
  for (int i = 1; i <= 10; ++i) {
    with_prior.predict_to(i / 30.0);
    with_prior.update(i / 30.0, 12.0 + 40.0 * i / 30.0);
  }
  EXPECT_NEAR(with_prior.rate_deg_s(), 40.0, 4.0);
  track::AngleKalman least_squares(0.5, 1e4, 3, false);
  const auto parabola = [](double t) { return 3.0 + 20.0 * t + 0.5 * 90.0 * t * t; };
  for (int i = 0; i < 3; ++i) least_squares.update(i / 30.0, parabola(i / 30.0));
  ASSERT_TRUE(least_squares.initialised());
  EXPECT_NEAR(least_squares.angle_deg(), parabola(2 / 30.0), 1e-9);
  EXPECT_NEAR(least_squares.rate_deg_s(), 20.0 + 90.0 * 2 / 30.0, 1e-6);
  KalmanParams bad;
  bad.init_rate_sigma_deg_s = 0;  // no prior and a single measurement: nothing fixes the rate
  EXPECT_THROW(bad.validate(), Error);
}

TEST(Kalman, StepIsFollowedWithinAFewFrames) {
  track::AngleKalman k(0.3, 2e4, 3, false);
  int settled = -1;
  for (int i = 0; i < 60; ++i) {
    const double t = i / 30.0, truth = i < 20 ? 0.0 : 10.0;
    k.predict_to(t);
    k.update(t, truth);
    if (i >= 20 && settled < 0 && std::fabs(k.angle_deg() - 10.0) < 0.5) settled = i - 20;
  }
  ASSERT_GE(settled, 0);
  EXPECT_LE(settled, 6);
}

TEST(Kalman, RollWrapsAtPlusMinus180) {
  track::AngleKalman k(0.3, 2e4, 3, true);
  for (int i = 0; i < 90; ++i) {  // 170° → 190° (= −170°) at 10°/s... then on
    const double t = i / 30.0, truth = wrap_deg_180(170.0 + 10.0 * t);
    k.predict_to(t);
    k.update(t, truth);
    if (!k.initialised()) continue;
    EXPECT_LT(std::fabs(wrap_deg_180(k.angle_deg() - truth)), 0.5) << "t " << t;
    EXPECT_GT(k.angle_deg(), -180.0);
    EXPECT_LE(k.angle_deg(), 180.0);
  }
}

TEST(Tracker, GateRejectsAnOutlierAndRecoversAfterARealManoeuvre) {
  TrackerParams p;
  p.filter = Filter::kKalman;
  Tracker tr(p);
  for (int i = 0; i < 30; ++i) tr.update(i / 30.0, Attitude{2.0, 1.0});
  // One wild detection (a wrong line): rejected, reported, the output stays put.
  const TrackerOutput o = tr.update(30 / 30.0, Attitude{70.0, -20.0});
  EXPECT_TRUE(o.gated);
  EXPECT_FALSE(o.measurement_used);
  EXPECT_NEAR(o.attitude.roll_deg, 2.0, 0.5);
  // A real, sudden change that persists: after `reinit_after` rejections the track restarts on it.
  bool reinit = false;
  TrackerOutput last;
  for (int i = 31; i < 45; ++i) {
    last = tr.update(i / 30.0, Attitude{40.0, 5.0});
    reinit |= last.reinitialised;
  }
  EXPECT_TRUE(reinit);
  EXPECT_NEAR(last.attitude.roll_deg, 40.0, 0.5);
  EXPECT_FALSE(last.gated);
}

TEST(Tracker, AltitudeGate) {
  TrackerParams p;
  p.filter = Filter::kNone;
  Tracker tr(p);
  EXPECT_FALSE(tr.update(0.0, Attitude{1, 1}, 3.0).has_attitude);  // below 8 m: not trusted
  EXPECT_TRUE(tr.update(0.1, Attitude{1, 1}, 20.0).has_attitude);
  EXPECT_TRUE(tr.update(0.2, Attitude{1, 1}, -1).has_attitude);  // unknown altitude: trusted
}

TEST(Tracker, GyroCarriesTheAttitudeThroughATwoSecondGap) {
  FlightOptions f;
  f.frames = 240;
  f.fps = 30;
  f.seed = 3;
  f.turbulence_deg = 1.0;
  f.gaps = {{3.0, 2.0, 60.0}};
  std::vector<FlightImu> imu;
  const auto truth = flight_trajectory(f, nullptr, &imu);
  std::vector<ImuSample> samples;
  for (auto& s : imu) samples.push_back({s.t_s, s.rate_rad_s[0], s.rate_rad_s[1], s.rate_rad_s[2]});
  TrackerParams p;
  p.filter = Filter::kKalman;

  Tracker tr(p);
  tr.add_imu(samples);
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0, 0.3);
  double gap_err = 0;
  int without = 0, beyond_2_sigma = 0, in_gap = 0;
  for (const auto& t : truth) {
    // The horizon is seen outside the pull-up (2.4 s to 5.6 s includes the ramps).
    const bool seen = t.t_s < 2.5 || t.t_s > 5.5;
    const auto z = seen ? std::optional<Attitude>(Attitude{t.attitude.roll_deg + n(rng), t.attitude.pitch_deg + n(rng)})
                        : std::nullopt;
    const TrackerOutput o = tr.update(t.t_s, z);
    if (!o.has_attitude) ++without;
    if (!seen) {
      const double er = std::fabs(wrap_deg_180(o.attitude.roll_deg - t.attitude.roll_deg)),
                   ep = std::fabs(o.attitude.pitch_deg - t.attitude.pitch_deg);
      gap_err = std::max({gap_err, er, ep});
      beyond_2_sigma += er > 2 * o.roll_sigma_deg || ep > 2 * o.pitch_sigma_deg;
      ++in_gap;
    }
  }
  EXPECT_EQ(without, 0);
  // Bias 0.4/−0.3/0.2 deg/s, mostly estimated before the gap (the camera's noise learned as it
  // flies): 3 s × the residual stays under 1.5°, and the filter's σ grows to cover it.
  EXPECT_LT(gap_err, 1.5);
  EXPECT_LE(beyond_2_sigma, in_gap / 10) << "of " << in_gap << " frames in the gap";
  const std::array<double, 3> b = tr.gyro_bias_deg_s();
  EXPECT_NEAR(b[0], 0.4, 0.3);
}

namespace {
// A manoeuvring flight's frames and gyro, with the camera's measurements (σ 0.3°) on every frame.
struct GyroRun {
  double max_err_deg = 0;
  int gyro_frames = 0, frames = 0;
};
GyroRun run_with_gyro(const std::function<bool(double)>& keep_sample, double imu_offset_s) {
  FlightOptions f;
  f.frames = 240;
  f.fps = 30;
  f.seed = 4;
  std::vector<FlightImu> imu;
  const auto truth = flight_trajectory(f, nullptr, &imu);
  std::vector<ImuSample> samples;
  for (auto& s : imu)
    if (keep_sample(s.t_s))
      samples.push_back({s.t_s + imu_offset_s, s.rate_rad_s[0], s.rate_rad_s[1], s.rate_rad_s[2]});
  TrackerParams p;
  p.filter = Filter::kKalman;
  Tracker tr(p);
  tr.add_imu(samples);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 0.3);
  GyroRun r;
  for (const auto& t : truth) {
    const TrackerOutput o = tr.update(t.t_s, Attitude{t.attitude.roll_deg + n(rng), t.attitude.pitch_deg + n(rng)});
    EXPECT_TRUE(o.has_attitude);
    r.max_err_deg = std::max({r.max_err_deg, std::fabs(wrap_deg_180(o.attitude.roll_deg - t.attitude.roll_deg)),
                              std::fabs(o.attitude.pitch_deg - t.attitude.pitch_deg)});
    r.gyro_frames += o.gyro_used;
    ++r.frames;
  }
  return r;
}
}  // namespace

// A gyro rate is held for at most GyroParams::max_hold_s: through a 1.5 s dropout, or with a log
// that does not cover the video, the camera carries the attitude, and the error stays that of
// the camera-only filter instead of growing with the held rate.
TEST(Tracker, AGyroDropoutOrALogOffsetInTimeFallsBackToTheCamera) {
  // The first 6 frames, until three third differences give the camera's noise a first
  // estimate, pass the camera through.
  constexpr int kStartFrames = 6;
  const GyroRun full = run_with_gyro([](double) { return true; }, 0.0);
  EXPECT_EQ(full.gyro_frames, full.frames - kStartFrames);
  EXPECT_LT(full.max_err_deg, 2.0);
  const GyroRun dropout = run_with_gyro([](double t) { return t < 3.0 || t > 4.5; }, 0.0);
  // The 45 frames of the dropout, less the 0.2 s hold, and the frame that restarts the gyro filter.
  EXPECT_LE(dropout.gyro_frames, full.gyro_frames - 38);
  EXPECT_GE(dropout.gyro_frames, full.gyro_frames - 45);
  EXPECT_LT(dropout.max_err_deg, 3.0);
  const GyroRun late = run_with_gyro([](double) { return true; }, 20.0);  // the log starts after the video
  EXPECT_EQ(late.gyro_frames, 0);
  EXPECT_LT(late.max_err_deg, 3.0);
}

// Rates no rate gyro gives (a log in deg/s read as rad/s, or corrupt) are refused.
TEST(Tracker, ImplausibleGyroRatesAndFilterSettingsAreRefused) {
  TrackerParams p;
  p.filter = Filter::kKalman;
  Tracker tr(p);
  EXPECT_THROW(tr.add_imu({{0.0, 1e300, 0.0, 0.0}}), Error);
  EXPECT_THROW(tr.add_imu({{0.0, 40.0, 0.0, 0.0}}), Error);
  EXPECT_THROW(tr.add_imu({{0.0, std::nan(""), 0.0, 0.0}}), Error);
  for (auto set : std::vector<std::function<void(TrackerParams&)>>{
           [](TrackerParams& q) { q.kalman.roll_meas_sigma_deg = INFINITY; },
           [](TrackerParams& q) { q.kalman.pitch_jerk_psd = 1e308; },
           [](TrackerParams& q) { q.gyro.max_hold_s = 0; },
       }) {
    TrackerParams q;
    set(q);
    EXPECT_THROW(q.validate(), Error);
  }
}

// The output contract holds whatever the track does: a fast climb extrapolated past 90° stays
// at the pole, and a measurement that is no attitude is refused (found by fuzz_compare).
TEST(Tracker, PitchStaysWithinNinetyDegrees) {
  TrackerParams p;
  p.filter = Filter::kKalman;
  p.gate.reinit_after = 1;
  Tracker tr(p);
  double highest = -90;
  for (int i = 0; i < 30; ++i) {
    const TrackerOutput o = tr.update(i / 30.0, Attitude{0, std::min(90.0, 60.0 + 2.0 * i)});
    if (o.has_attitude) highest = std::max(highest, o.attitude.pitch_deg);
    const auto pred = tr.predict((i + 0.5) / 30.0);
    EXPECT_LE(pred ? pred->pitch_deg : 0.0, 90.0);
  }
  EXPECT_LE(highest, 90.0);
  EXPECT_GT(highest, 85.0);
  EXPECT_THROW(tr.update(1.1, Attitude{0, 95}), Error);
  EXPECT_THROW(tr.update(1.2, Attitude{std::nan(""), 0}), Error);
  EXPECT_THROW(tr.update(std::nan(""), Attitude{0, 0}), Error);
}

TEST(Tracker, WithoutAGyroNoHorizonMeansNoAttitude) {
  TrackerParams p;
  p.filter = Filter::kKalman;
  Tracker tr(p);
  for (int i = 0; i < 10; ++i) tr.update(i / 30.0, Attitude{5, 2});
  int with = 0;
  for (int i = 10; i < 40; ++i) with += tr.update(i / 30.0, std::nullopt).has_attitude;
  EXPECT_EQ(with, 0);
}

TEST(Tracker, ImuCsvErrorsNameTheFile) {
  test::TempDir d("imu");
  // The reader's message for a file it refuses ("accepted" when it takes the file).
  auto refusal = [&](const char* name, const std::string& text) -> std::string {
    std::ofstream(d.path / name) << text;
    try {
      read_imu_csv((d.path / name).string());
    } catch (const Error& e) { return e.what(); }
    return "accepted";
  };
  const std::string bad = refusal("bad.csv", "t_s,gx_rad_s,gy_rad_s,gz_rad_s\n0,0,0,0\n0.1,x,0,0\n");
  EXPECT_NE(bad.find("bad.csv: line 3, column gx_rad_s: 'x'"), std::string::npos) << bad;
  // Trailing text is not a number; a byte-order mark and spaces around the commas are not part of
  // the header.
  std::ofstream(d.path / "xyz.csv") << "t_s,gx_rad_s,gy_rad_s,gz_rad_s\n0,0.204xyz,0,0\n";
  EXPECT_THROW(read_imu_csv((d.path / "xyz.csv").string()), Error);
  std::ofstream(d.path / "bom.csv") << "\xEF\xBB\xBFt_s , gx_rad_s, gy_rad_s ,gz_rad_s\n0, 0.1 ,0,0\n";
  EXPECT_DOUBLE_EQ(read_imu_csv((d.path / "bom.csv").string()).samples.at(0).gx_rad_s, 0.1);
  // A rate no gyro gives (a log in deg/s) is refused by the reader, where the file and line are known.
  const std::string degrees = refusal("degrees.csv", "t_s,gx_rad_s,gy_rad_s,gz_rad_s\n0,0,0,0\n0.005,0,40,0\n");
  EXPECT_NE(degrees.find("degrees.csv: line 3, column gy_rad_s: 40 is faster than any gyro"), std::string::npos)
      << degrees;
  // A time in nanoseconds since the epoch, and one a double cannot step by a frame (the fuzzer's):
  // refused by the reader, for IMU and telemetry logs alike.
  const std::string ns = refusal("ns.csv", "t_s,gx_rad_s,gy_rad_s,gz_rad_s\n1765000000000000000,0,0,0\n");
  EXPECT_NE(ns.find("ns.csv: line 2, column t_s: 1765000000000000000 is not a time in seconds"), std::string::npos)
      << ns;
  std::ofstream(d.path / "huge.csv") << "t_s,altitude_m\n" << std::string(127, '3') << ",5\n";
  EXPECT_THROW(read_telemetry_csv((d.path / "huge.csv").string()), Error);
  std::ofstream(d.path / "epoch.csv") << "t_s,gx_rad_s,gy_rad_s,gz_rad_s\n1765000000.25,0,0,0\n";
  EXPECT_DOUBLE_EQ(read_imu_csv((d.path / "epoch.csv").string()).samples.at(0).t_s, 1765000000.25);  // Unix time
  std::ofstream(d.path / "ok.csv") << "t_s,gx_rad_s,gy_rad_s,gz_rad_s,altitude_m\n0,0.1,0,0,5\n1,0.1,0,0,15\n";
  const ImuLog log = read_imu_csv((d.path / "ok.csv").string());
  EXPECT_EQ(log.samples.size(), 2u);
  EXPECT_NEAR(log.altitude_at(0.5), 10.0, 1e-12);
}

namespace {
// A flight's true attitudes measured with white noise of σ `sigma_deg` per angle, run through a
// tracker with the default parameters (adaptive noise) or with fixed noise. Returns, per angle,
// the filtered/raw error variance, and the fractions of errors within 1σ and 2σ of the output.
struct NoiseRun {
  double ratio[2] = {0, 0}, within1[2] = {0, 0}, within2[2] = {0, 0}, learned_sigma[2] = {0, 0};
  bool finite = true;
};
// With `gyro`, the flight's gyro log (FlightOptions' noise and bias) is fused too.
NoiseRun run_with_noise(const FlightOptions& f, double sigma_deg, NoiseModel noise, uint32_t seed, bool gyro = false) {
  TrackerParams p;
  p.filter = Filter::kKalman;
  p.kalman.noise = noise;
  Tracker tr(p);
  if (gyro) {
    std::vector<FlightImu> imu;
    flight_trajectory(f, nullptr, &imu);
    std::vector<ImuSample> samples;
    for (const FlightImu& s : imu) samples.push_back({s.t_s, s.rate_rad_s[0], s.rate_rad_s[1], s.rate_rad_s[2]});
    tr.add_imu(samples);
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, sigma_deg);
  double se_raw[2] = {0, 0}, se[2] = {0, 0};
  NoiseRun r;
  int frames = 0;
  for (const SimTruth& t : flight_trajectory(f)) {
    const double truth[2] = {t.attitude.roll_deg, t.attitude.pitch_deg};
    const double z[2] = {truth[0] + n(rng), truth[1] + n(rng)};
    const TrackerOutput o = tr.update(t.t_s, Attitude{z[0], z[1]});
    const double est[2] = {o.attitude.roll_deg, o.attitude.pitch_deg}, sig[2] = {o.roll_sigma_deg, o.pitch_sigma_deg};
    for (int a = 0; a < 2; ++a) {
      const double e = wrap_deg_180(est[a] - truth[a]), er = z[a] - truth[a];
      r.finite = r.finite && std::isfinite(e) && std::isfinite(sig[a]);
      se[a] += e * e;
      se_raw[a] += er * er;
      r.within1[a] += std::fabs(e) <= sig[a];
      r.within2[a] += std::fabs(e) <= 2 * sig[a];
    }
    r.learned_sigma[0] = o.roll_meas_sigma_deg;
    r.learned_sigma[1] = o.pitch_meas_sigma_deg;
    ++frames;
  }
  for (int a = 0; a < 2; ++a) {
    r.ratio[a] = se[a] / se_raw[a];
    r.within1[a] /= frames;
    r.within2[a] /= frames;
  }
  return r;
}

FlightOptions manoeuvres(uint64_t seed, double turbulence_deg = 0) {
  FlightOptions f;
  f.frames = 600;  // 20 s at 30 fps, manoeuvres of ±35° in roll
  f.seed = seed;
  f.turbulence_deg = turbulence_deg;
  return f;
}
}  // namespace

// The noise learned from the measurements alone is the measurement noise, from a sharp 0.02° to a
// shaky 0.5°, through ±35° manoeuvres. Turbulence up to 3 Hz puts motion where the noise shows
// (a 1° gust moves a third difference more than 0.02° of noise does): a small σ is then
// underestimated, which is the safe side (the filter follows the measurements more closely).
TEST(Tracker, AdaptiveNoiseLearnsTheMeasurementSigma) {
  for (const double sigma : {0.02, 0.5}) {
    const NoiseRun r = run_with_noise(manoeuvres(11), sigma, NoiseModel::kAdaptive, 5);
    EXPECT_NEAR(r.learned_sigma[0], sigma, 0.2 * sigma) << "roll, σ " << sigma;
    EXPECT_NEAR(r.learned_sigma[1], sigma, 0.2 * sigma) << "pitch, σ " << sigma;
    const NoiseRun gusts = run_with_noise(manoeuvres(11, 1.0), sigma, NoiseModel::kAdaptive, 5);
    for (int a = 0; a < 2; ++a) {
      EXPECT_LE(gusts.learned_sigma[a], 1.2 * sigma) << "angle " << a << ", σ " << sigma << ", turbulence";
      EXPECT_GE(gusts.learned_sigma[a], 0.4 * sigma) << "angle " << a << ", σ " << sigma << ", turbulence";
    }
  }
}

// Issue "attitude over time that never hurts": with sharp measurements the default filter does
// not add error, through harsh turbulence too; with noisy ones it removes much of it, and its 1σ
// is honest. The fixed noise figures fail the sharp case.
TEST(Tracker, AdaptiveNoiseNeverHurtsAndSmoothsWhatItCan) {
  const NoiseRun sharp = run_with_noise(manoeuvres(12), 0.02, NoiseModel::kAdaptive, 6);
  const NoiseRun harsh = run_with_noise(manoeuvres(13, 2.0), 0.02, NoiseModel::kAdaptive, 7);
  const NoiseRun shaky = run_with_noise(manoeuvres(14), 0.5, NoiseModel::kAdaptive, 8);
  const NoiseRun sharp_fixed = run_with_noise(manoeuvres(12), 0.02, NoiseModel::kFixed, 6);
  for (int a = 0; a < 2; ++a) {
    EXPECT_TRUE(sharp.finite && harsh.finite && shaky.finite);
    EXPECT_LE(sharp.ratio[a], 1.0) << "angle " << a;
    EXPECT_LE(harsh.ratio[a], 1.1) << "angle " << a;
    EXPECT_LE(shaky.ratio[a], 0.6) << "angle " << a;
    EXPECT_GT(sharp_fixed.ratio[a], 2.0) << "angle " << a;
    EXPECT_GE(shaky.within1[a], 0.55) << "angle " << a;
    EXPECT_LE(shaky.within1[a], 0.8) << "angle " << a;
    EXPECT_GE(shaky.within2[a], 0.9) << "angle " << a;
  }
}

// With a gyro (0.2°/s noise per 200 Hz sample, unknown biases of up to 0.4°/s) and a sharp camera
// (σ 0.005°, about the raw error on clear renders), the fused error stays under the camera's
// from the first frames: the gyro filter weighs the camera by a first estimate of its noise as
// soon as one exists, and passes it through before.
TEST(Tracker, TheGyroFilterNeverHurtsASharpCamera) {
  const NoiseRun sharp = run_with_noise(manoeuvres(16), 0.005, NoiseModel::kAdaptive, 10, true);
  const NoiseRun shaky = run_with_noise(manoeuvres(17), 0.5, NoiseModel::kAdaptive, 11, true);
  for (int a = 0; a < 2; ++a) {
    EXPECT_TRUE(sharp.finite && shaky.finite);
    EXPECT_LE(sharp.ratio[a], 0.8) << "angle " << a;
    EXPECT_LE(shaky.ratio[a], 0.15) << "angle " << a;
  }
}

// A stretch without a horizon ends the run of differences; what was learned stays, the track
// restarts, and nothing is NaN.
TEST(Tracker, AdaptiveNoiseRestartsCleanlyAfterAGap) {
  FlightOptions f = manoeuvres(15);
  TrackerParams p;
  p.filter = Filter::kKalman;
  Tracker tr(p);
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0, 0.3);
  double before = 0, worst_after = 0;
  for (const SimTruth& t : flight_trajectory(f)) {
    const bool seen = t.t_s < 6 || t.t_s > 9;
    const auto z = seen ? std::optional<Attitude>(Attitude{t.attitude.roll_deg + n(rng), t.attitude.pitch_deg + n(rng)})
                        : std::nullopt;
    const TrackerOutput o = tr.update(t.t_s, z);
    if (t.t_s < 6) before = o.roll_meas_sigma_deg;
    if (t.t_s > 9.5 && o.has_attitude) {
      ASSERT_TRUE(std::isfinite(o.attitude.roll_deg) && std::isfinite(o.roll_sigma_deg));
      EXPECT_NEAR(o.roll_meas_sigma_deg, 0.3, 0.08);
      worst_after = std::max(worst_after, std::fabs(wrap_deg_180(o.attitude.roll_deg - t.attitude.roll_deg)));
    }
  }
  EXPECT_NEAR(before, 0.3, 0.08);
  EXPECT_LT(worst_after, 1.5);
}

// The estimate stays within its bounds whatever comes: a still camera (no noise at all), a
// 100° jump, frames at uneven times.
TEST(NoiseEstimator, StaysWithinItsBounds) {
  const track::NoiseEstimatorParams p;
  track::NoiseEstimator still(p, false, 0.3), jumpy(p, false, 0.3);
  for (int i = 0; i < 200; ++i) {
    still.add(i / 30.0, 5.0);
    jumpy.add(i / 30.0 + (i % 7 == 3 ? 0.004 : 0.0), i % 50 == 25 ? 100.0 : 0.0);
  }
  EXPECT_TRUE(still.learned());
  EXPECT_NEAR(std::sqrt(still.meas_var()), p.min_sigma_deg, 1e-12);
  for (const auto* e : {&still, &jumpy}) {
    EXPECT_GE(e->meas_var(), p.min_sigma_deg * p.min_sigma_deg);
    EXPECT_LE(e->meas_var(), p.max_sigma_deg * p.max_sigma_deg);
    EXPECT_GE(e->jerk_psd(), p.min_jerk_psd);
    EXPECT_LE(e->jerk_psd(), p.max_jerk_psd);
  }
}
