// Sensor logs at the library's edge: gyro rates for the tracker's fusion and altitude for its
// gate, from CSV files.
#pragma once

#include "horizon/tracker.hpp"

#include <string>
#include <utility>
#include <vector>

namespace horizon {

// The largest |t_s| a log may carry, in seconds: centuries, so Unix time in seconds passes, and
// small enough that a double still resolves microseconds. A larger time is a log in ms, µs or ns
// since the epoch, or a corrupt cell; where a frame's step no longer changes a double, a loop over
// the log's time never ends.
inline constexpr double kMaxLogTimeS = 1e10;

struct ImuLog {
  std::vector<ImuSample> samples;
  std::vector<std::pair<double, double>> altitude;  // (t_s, altitude_m)
  double altitude_at(double t_s) const;             // linear interpolation; −1 when none
};

// An IMU CSV `t_s,gx_rad_s,gy_rad_s,gz_rad_s` (more columns may follow; an `altitude_m` column,
// if present, fills `altitude`). Throws horizon::Error naming the file and row, for a time beyond
// kMaxLogTimeS too.
ImuLog read_imu_csv(const std::string& path);
// A telemetry CSV with `t_s,altitude_m` (more columns may follow): only `altitude` is filled.
ImuLog read_telemetry_csv(const std::string& path);

}  // namespace horizon
