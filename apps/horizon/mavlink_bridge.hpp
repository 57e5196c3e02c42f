// detect --mavlink: our attitude out to the link (HEARTBEAT, ATTITUDE, ATTITUDE_QUATERNION), and
// the autopilot's gyro (HIGHRES_IMU, SCALED_IMU) and altitude (GLOBAL_POSITION_INT, ALTITUDE) in.
#pragma once

#include "horizon/mavlink.hpp"
#include "horizon/sensor_log.hpp"

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace horizon::cli {

struct MavlinkArgs {
  std::string spec;                // udp:HOST:PORT, udpin:HOST:PORT or serial:DEVICE:BAUD; empty: none
  int sysid = 1;                   // the vehicle's system, so that a ground station groups us with it
  int compid = 191;                // MAV_COMP_ID_ONBOARD_COMPUTER
  double time_offset_s = 0;        // frame time = autopilot time + this
  double first_gyro_wait_s = 5.0;  // how long the first frame waits for the autopilot's IMU stream
};

class MavlinkBridge {
 public:
  explicit MavlinkBridge(const MavlinkArgs& args);  // throws horizon::Error for a bad link
  // Reads what has arrived; the gyro samples and altitudes go to `log` (in time order), the new
  // gyro samples also to `new_gyro`.
  void poll(ImuLog& log, std::vector<ImuSample>& new_gyro, int timeout_ms = 0);
  // Waits until the gyro covers frame time t_s: the first time up to first_gyro_wait_s (the
  // stream may not have started), later up to 0.2 s, and not at all when no gyro came in the
  // first wait. Returns false when it does not.
  bool wait_for_gyro(double t_s, ImuLog& log, std::vector<ImuSample>& new_gyro);
  // One row's attitude (degrees), and the heartbeat once a second.
  void send_attitude(double roll_deg, double pitch_deg);
  void heartbeat_if_due();
  int64_t gyro_samples() const { return gyro_samples_; }
  int64_t altitudes() const { return altitudes_; }

 private:
  void take(const mavlink::Packet& p, ImuLog& log, std::vector<ImuSample>& new_gyro);
  MavlinkArgs args_;
  mavlink::Link link_;
  std::chrono::steady_clock::time_point start_, last_heartbeat_{};
  std::vector<mavlink::Packet> packets_;
  int64_t gyro_samples_ = 0, altitudes_ = 0;
  bool waited_first_ = false;
};

}  // namespace horizon::cli
