#include "mavlink_bridge.hpp"

#include "horizon/angles.hpp"
#include "horizon/error.hpp"

#include <algorithm>

namespace horizon::cli {

namespace {
uint8_t id_or_throw(int v, const char* what) {
  if (v < 1 || v > 255) throw Error(std::string("--mavlink-") + what + " " + std::to_string(v) + ": expected 1-255");
  return uint8_t(v);
}
}  // namespace

MavlinkBridge::MavlinkBridge(const MavlinkArgs& a)
    : args_(a),
      link_(a.spec, id_or_throw(a.sysid, "sysid"), id_or_throw(a.compid, "compid")),
      start_(std::chrono::steady_clock::now()) {
  heartbeat_if_due();
}

// Gyro and altitude samples, on the frames' clock; a repeated or late (out of order) one is
// dropped, so that both logs stay in time order.
void MavlinkBridge::take(const mavlink::Packet& p, ImuLog& log, std::vector<ImuSample>& new_gyro) {
  std::optional<ImuSample> g;
  std::optional<std::pair<double, double>> alt;  // (t_s, altitude_m above home)
  if (const auto m = mavlink::as_highres_imu(p))
    g = ImuSample{double(m->time_usec) * 1e-6, m->xgyro_rad_s, m->ygyro_rad_s, m->zgyro_rad_s};
  else if (const auto s = mavlink::as_scaled_imu(p))
    g = ImuSample{s->time_boot_ms * 1e-3, s->xgyro_mrad_s * 1e-3, s->ygyro_mrad_s * 1e-3, s->zgyro_mrad_s * 1e-3};
  else if (const auto gp = mavlink::as_global_position_int(p))
    alt = {gp->time_boot_ms * 1e-3, gp->relative_alt_mm * 1e-3};
  else if (const auto al = mavlink::as_altitude(p))
    alt = {double(al->time_usec) * 1e-6, al->altitude_relative_m};
  if (alt) {
    alt->first += args_.time_offset_s;
    if (log.altitude.empty() || alt->first > log.altitude.back().first) {
      log.altitude.push_back(*alt);
      ++altitudes_;
    }
  }
  if (!g) return;
  g->t_s += args_.time_offset_s;
  if (!log.samples.empty() && g->t_s <= log.samples.back().t_s) return;
  log.samples.push_back(*g);
  new_gyro.push_back(*g);
  ++gyro_samples_;
}

void MavlinkBridge::poll(ImuLog& log, std::vector<ImuSample>& new_gyro, int timeout_ms) {
  packets_.clear();
  link_.receive(packets_, timeout_ms);
  for (const auto& p : packets_) take(p, log, new_gyro);
  heartbeat_if_due();
}

bool MavlinkBridge::wait_for_gyro(double t_s, ImuLog& log, std::vector<ImuSample>& new_gyro) {
  // The first frame waits for the stream to start; without one, no frame waits again.
  const double budget_s = !waited_first_ ? args_.first_gyro_wait_s : gyro_samples_ > 0 ? 0.2 : 0.0;
  waited_first_ = true;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(budget_s);
  poll(log, new_gyro, 0);
  while (log.samples.empty() || log.samples.back().t_s < t_s) {
    const auto left = std::chrono::duration<double, std::milli>(until - std::chrono::steady_clock::now()).count();
    if (left <= 0) return false;
    poll(log, new_gyro, int(std::min(left, 50.0)) + 1);
  }
  return true;
}

void MavlinkBridge::send_attitude(double roll_deg, double pitch_deg) {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start_);
  mavlink::AttitudeMsg a;
  a.time_boot_ms = uint32_t(ms.count());
  a.roll_rad = float(roll_deg * kRadPerDeg);
  a.pitch_rad = float(pitch_deg * kRadPerDeg);
  link_.send(mavlink::pack(a));
  mavlink::AttitudeQuaternionMsg q;
  q.time_boot_ms = a.time_boot_ms;
  q.q = mavlink::quaternion_from_euler(roll_deg * kRadPerDeg, pitch_deg * kRadPerDeg, 0.0);
  link_.send(mavlink::pack(q));
  heartbeat_if_due();
}

void MavlinkBridge::heartbeat_if_due() {
  const auto now = std::chrono::steady_clock::now();
  if (last_heartbeat_ != std::chrono::steady_clock::time_point{} && now - last_heartbeat_ < std::chrono::seconds(1))
    return;
  if (link_.send(mavlink::pack(mavlink::Heartbeat{}))) last_heartbeat_ = now;  // else: no peer yet
}

}  // namespace horizon::cli
