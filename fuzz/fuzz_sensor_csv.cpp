// IMU and telemetry logs: either samples that are finite, bounded and in time order, which the
// tracker takes without an error or a NaN out, or horizon::Error naming the file.
#include "fuzz_util.hpp"

#include "horizon/error.hpp"
#include "horizon/sensor_log.hpp"
#include "horizon/tracker.hpp"

#include <cmath>

namespace {
using namespace horizon;

// The gyro-fused tracker over the log's span, one frame every 1/30 s, with a level horizon.
void track(const ImuLog& log) {
  if (log.samples.empty()) return;
  TrackerParams p;
  p.filter = Filter::kKalman;
  Tracker tracker(p);
  tracker.add_imu(log.samples);
  const double t0 = log.samples.front().t_s, t1 = std::min(log.samples.back().t_s, t0 + 2.0);
  for (double t = t0; t <= t1; t += 1.0 / 30) {
    const TrackerOutput o = tracker.update(t, Attitude{0, 0}, log.altitude_at(t));
    if (!o.has_attitude) continue;
    FUZZ_CHECK(std::isfinite(o.attitude.roll_deg) && o.attitude.roll_deg > -180 && o.attitude.roll_deg <= 180);
    FUZZ_CHECK(std::isfinite(o.attitude.pitch_deg) && std::fabs(o.attitude.pitch_deg) <= 90);
  }
}

void check(const ImuLog& log) {
  double last = -INFINITY;
  for (const ImuSample& s : log.samples) {
    FUZZ_CHECK(std::isfinite(s.t_s) && s.t_s >= last);
    FUZZ_CHECK(std::isfinite(s.gx_rad_s) && std::isfinite(s.gy_rad_s) && std::isfinite(s.gz_rad_s));
    last = s.t_s;
  }
  for (const auto& [t, alt] : log.altitude) FUZZ_CHECK(std::isfinite(t) && std::isfinite(alt));
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz::write_input("log.csv", data, size);
  for (const bool imu : {true, false}) {
    ImuLog log;
    try {
      log = imu ? read_imu_csv(path) : read_telemetry_csv(path);
    } catch (const Error& e) {
      FUZZ_CHECK(std::string(e.what()).find(path) != std::string::npos);
      continue;
    }
    check(log);
    track(log);  // a log the reader takes, the tracker takes: its refusals name no file
  }
  return 0;
}
