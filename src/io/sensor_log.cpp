#include "horizon/sensor_log.hpp"

#include "horizon/csv.hpp"

#include <algorithm>
#include <cmath>

namespace horizon {

namespace {
ImuLog read_log(const std::string& path, bool rates) {
  const CsvTable t = read_csv(path, rates ? "IMU file" : "telemetry file");
  const int ct = t.column("t_s"), cx = t.column("gx_rad_s"), cy = t.column("gy_rad_s"), cz = t.column("gz_rad_s"),
            ca = t.column("altitude_m");
  if (rates && (ct < 0 || cx < 0 || cy < 0 || cz < 0))
    throw Error(path + ": expected the header t_s,gx_rad_s,gy_rad_s,gz_rad_s");
  if (!rates && (ct < 0 || ca < 0)) throw Error(path + ": expected the columns t_s and altitude_m");
  ImuLog log;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const std::string row = std::to_string(t.line[i]);
    // A whole number in every cell (CsvTable::number names the line, the column and the text).
    auto need = [&](int c) {
      const double x = t.number(i, c, std::nan(""));
      if (!std::isfinite(x))
        throw Error(path + ": line " + row + ", column " + t.header[size_t(c)] + ": '" + t.cell(i, c) +
                    "' is not a finite number");
      return x;
    };
    // A rate no gyro gives: a log in deg/s or mrad/s, or a corrupt cell.
    auto rate = [&](int c) {
      const double x = need(c);
      if (std::fabs(x) > kMaxGyroRateRadS)
        throw Error(path + ": line " + row + ", column " + t.header[size_t(c)] + ": " + t.cell(i, c) +
                    " is faster than any gyro (" + std::to_string(int(kMaxGyroRateRadS)) +
                    " rad/s); the rates must be in rad/s");
      return x;
    };
    // A time in seconds (kMaxLogTimeS): a log in ms, µs or ns since the epoch, or a corrupt cell.
    auto time = [&](int c) {
      const double x = need(c);
      if (std::fabs(x) > kMaxLogTimeS)
        throw Error(path + ": line " + row + ", column " + t.header[size_t(c)] + ": " + t.cell(i, c) +
                    " is not a time in seconds (at most 1e10 s); the times must be in seconds");
      return x;
    };
    ImuSample s{time(ct), 0, 0, 0};
    if (rates) s = {s.t_s, rate(cx), rate(cy), rate(cz)};
    if (rates && !log.samples.empty() && s.t_s < log.samples.back().t_s)
      throw Error(path + ": line " + row + " goes back in time");
    if (rates) log.samples.push_back(s);
    if (!t.cell(i, ca).empty()) log.altitude.emplace_back(s.t_s, need(ca));
  }
  if (rates && log.samples.empty()) throw Error(path + ": no IMU samples");
  return log;
}
}  // namespace

ImuLog read_imu_csv(const std::string& path) { return read_log(path, true); }
ImuLog read_telemetry_csv(const std::string& path) { return read_log(path, false); }

double ImuLog::altitude_at(double t) const {
  if (altitude.empty()) return -1;
  if (t <= altitude.front().first) return altitude.front().second;
  if (t >= altitude.back().first) return altitude.back().second;
  auto it = std::lower_bound(altitude.begin(), altitude.end(), std::make_pair(t, -1e300));
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double f = (t - a.first) / std::max(1e-12, b.first - a.first);
  return a.second + f * (b.second - a.second);
}

}  // namespace horizon
