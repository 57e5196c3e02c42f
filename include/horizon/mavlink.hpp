// MAVLink v2 (tooling target horizon_io): a small codec for the messages Horizon sends and
// reads, and a link over UDP or a serial port.
//
// Framing (mavlink.io, "Packet Serialization"): 0xFD, payload length, incompat and compat flags
// (0: no signing), sequence, system and component IDs, a 24-bit message ID, the payload (its
// trailing zero bytes cut), and CRC-16/MCRF4XX (X.25) over every byte after 0xFD and then the
// message's CRC_EXTRA. Fields are little-endian, ordered by size as the XML definitions say.
// Signing is not supported: signed packets are read (their signature skipped) but not checked.
//
// Thread safety: a Parser or a Link is used by one thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace horizon::mavlink {

enum MessageId : uint32_t {
  kHeartbeat = 0,
  kScaledImu = 26,
  kAttitude = 30,
  kAttitudeQuaternion = 31,
  kGlobalPositionInt = 33,
  kHighresImu = 105,
  kTimesync = 111,
  kAltitude = 141,
};

// CRC-16/MCRF4XX as MAVLink accumulates it (init 0xFFFF).
uint16_t crc_accumulate(uint8_t byte, uint16_t crc);
// The CRC_EXTRA and the full payload length of a message this codec knows; nullopt otherwise.
struct MessageInfo {
  uint8_t crc_extra = 0;
  uint8_t length = 0;  // with the extension fields
};
std::optional<MessageInfo> message_info(uint32_t msgid);

struct Packet {
  uint8_t seq = 0, sysid = 0, compid = 0;
  uint32_t msgid = 0;
  std::vector<uint8_t> payload;  // decoded packets: zero-extended to the message's full length
};

// One v2 frame of `p` (its payload's trailing zeros cut). Throws horizon::Error for a message
// this codec does not know.
std::vector<uint8_t> encode(const Packet& p);

// Bytes in, packets out: resynchronises on 0xFD after garbage; a frame whose CRC fails is
// dropped and counted, and so is a known message's frame with an impossible length.
class Parser {
 public:
  void push(const uint8_t* data, size_t n, std::vector<Packet>& out);
  uint64_t crc_errors() const { return crc_errors_; }
  uint64_t unknown() const { return unknown_; }  // frames of messages this codec does not know

 private:
  std::vector<uint8_t> buf_;
  uint64_t crc_errors_ = 0, unknown_ = 0;
};

// The messages, in SI-like units as MAVLink defines them.
struct Heartbeat {
  uint32_t custom_mode = 0;
  uint8_t type = 18;      // MAV_TYPE_ONBOARD_CONTROLLER
  uint8_t autopilot = 8;  // MAV_AUTOPILOT_INVALID: not a flight controller
  uint8_t base_mode = 0;
  uint8_t system_status = 4;  // MAV_STATE_ACTIVE
  uint8_t mavlink_version = 3;
};
struct AttitudeMsg {  // ATTITUDE (#30): body FRD against NED, rad and rad/s
  uint32_t time_boot_ms = 0;
  float roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  float rollspeed_rad_s = 0, pitchspeed_rad_s = 0, yawspeed_rad_s = 0;
};
struct AttitudeQuaternionMsg {  // ATTITUDE_QUATERNION (#31): q = (w, x, y, z), NED to body
  uint32_t time_boot_ms = 0;
  std::array<float, 4> q{1, 0, 0, 0};
  float rollspeed_rad_s = 0, pitchspeed_rad_s = 0, yawspeed_rad_s = 0;
};
struct HighresImuMsg {  // HIGHRES_IMU (#105): the fields Horizon uses
  uint64_t time_usec = 0;
  float xacc = 0, yacc = 0, zacc = 0;                       // m/s²
  float xgyro_rad_s = 0, ygyro_rad_s = 0, zgyro_rad_s = 0;  // body rates
  uint16_t fields_updated = 0;
};
struct ScaledImuMsg {  // SCALED_IMU (#26)
  uint32_t time_boot_ms = 0;
  int16_t xgyro_mrad_s = 0, ygyro_mrad_s = 0, zgyro_mrad_s = 0;
};
struct GlobalPositionIntMsg {  // GLOBAL_POSITION_INT (#33)
  uint32_t time_boot_ms = 0;
  int32_t lat_e7 = 0, lon_e7 = 0, alt_mm = 0, relative_alt_mm = 0;
};
struct AltitudeMsg {  // ALTITUDE (#141)
  uint64_t time_usec = 0;
  float altitude_amsl_m = 0, altitude_relative_m = 0;
};
struct TimesyncMsg {  // TIMESYNC (#111): tc1 = 0 in a request, the responder's time in a reply (ns)
  int64_t tc1 = 0, ts1 = 0;
};

Packet pack(const Heartbeat& m);
Packet pack(const AttitudeMsg& m);
Packet pack(const AttitudeQuaternionMsg& m);
Packet pack(const HighresImuMsg& m);
Packet pack(const ScaledImuMsg& m);
Packet pack(const GlobalPositionIntMsg& m);
Packet pack(const AltitudeMsg& m);
Packet pack(const TimesyncMsg& m);
// Decoders: nullopt when the packet is another message.
std::optional<Heartbeat> as_heartbeat(const Packet& p);
std::optional<AttitudeMsg> as_attitude(const Packet& p);
std::optional<HighresImuMsg> as_highres_imu(const Packet& p);
std::optional<ScaledImuMsg> as_scaled_imu(const Packet& p);
std::optional<GlobalPositionIntMsg> as_global_position_int(const Packet& p);
std::optional<AltitudeMsg> as_altitude(const Packet& p);
std::optional<TimesyncMsg> as_timesync(const Packet& p);

// The quaternion of roll, pitch, yaw (rad; R = Rz(yaw)·Ry(pitch)·Rx(roll)), as (w, x, y, z).
std::array<float, 4> quaternion_from_euler(double roll_rad, double pitch_rad, double yaw_rad);

// A link to the autopilot or the ground station:
//   "udp:HOST:PORT"    send to HOST:PORT; what comes back to our socket is read;
//   "udpin:HOST:PORT"  listen on HOST:PORT (0.0.0.0 for every interface); send to the last sender;
//   "serial:DEVICE:BAUD"  a serial port, 8N1, raw.
// Throws horizon::Error naming the spec and what was wrong.
class Link {
 public:
  explicit Link(const std::string& spec, uint8_t sysid = 1, uint8_t compid = 191);
  ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;
  // Frames `p` with our IDs and the next sequence number, and sends it. Returns false when it
  // could not be sent (no peer yet on udpin, a full buffer); never throws for the network.
  bool send(Packet p);
  // The packets that arrived, waiting up to timeout_ms for the first; never throws.
  void receive(std::vector<Packet>& out, int timeout_ms = 0);
  const Parser& parser() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace horizon::mavlink
