// The MAVLink v2 codec: framing, CRC and the messages of horizon/mavlink.hpp. Offsets and
// CRC_EXTRA values are those of common.xml and minimal.xml (fields ordered by size).
#include "horizon/mavlink.hpp"

#include "horizon/error.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

namespace horizon::mavlink {

static_assert(std::endian::native == std::endian::little, "the codec copies fields as little-endian");

namespace {
constexpr uint8_t kStx = 0xFD;
constexpr size_t kHeader = 10;  // STX, len, incompat, compat, seq, sysid, compid, msgid × 3
constexpr uint8_t kSigned = 0x01;

template <typename T>
void put(std::vector<uint8_t>& b, size_t offset, T v) {
  std::memcpy(b.data() + offset, &v, sizeof v);
}
template <typename T>
T get(const std::vector<uint8_t>& b, size_t offset) {
  T v;
  std::memcpy(&v, b.data() + offset, sizeof v);
  return v;
}

Packet empty(uint32_t msgid) {
  Packet p;
  p.msgid = msgid;
  p.payload.assign(message_info(msgid)->length, 0);
  return p;
}

bool is(const Packet& p, uint32_t msgid) {
  const auto info = message_info(msgid);
  return p.msgid == msgid && info && p.payload.size() >= info->length;
}

uint16_t frame_crc(const uint8_t* bytes_after_stx, size_t n, uint8_t crc_extra) {
  uint16_t crc = 0xFFFF;
  for (size_t i = 0; i < n; ++i) crc = crc_accumulate(bytes_after_stx[i], crc);
  return crc_accumulate(crc_extra, crc);
}
}  // namespace

uint16_t crc_accumulate(uint8_t byte, uint16_t crc) {
  uint8_t t = byte ^ uint8_t(crc & 0xFF);
  t ^= uint8_t(t << 4);
  return uint16_t((crc >> 8) ^ (uint16_t(t) << 8) ^ (uint16_t(t) << 3) ^ (t >> 4));
}

std::optional<MessageInfo> message_info(uint32_t msgid) {
  switch (msgid) {
    case kHeartbeat: return MessageInfo{50, 9};
    case kScaledImu: return MessageInfo{170, 24};
    case kAttitude: return MessageInfo{39, 28};
    case kAttitudeQuaternion: return MessageInfo{246, 48};
    case kGlobalPositionInt: return MessageInfo{104, 28};
    case kHighresImu: return MessageInfo{93, 63};
    case kTimesync: return MessageInfo{34, 18};
    case kAltitude: return MessageInfo{47, 32};
    default: return std::nullopt;
  }
}

std::vector<uint8_t> encode(const Packet& p) {
  const auto info = message_info(p.msgid);
  if (!info) throw Error("mavlink: message " + std::to_string(p.msgid) + " is not one this codec knows");
  size_t len = std::min(p.payload.size(), size_t(info->length));
  while (len > 1 && p.payload[len - 1] == 0) --len;  // v2 truncation keeps at least one byte
  std::vector<uint8_t> f(kHeader + len + 2);
  f[0] = kStx;
  f[1] = uint8_t(len);
  f[2] = f[3] = 0;
  f[4] = p.seq;
  f[5] = p.sysid;
  f[6] = p.compid;
  f[7] = uint8_t(p.msgid);
  f[8] = uint8_t(p.msgid >> 8);
  f[9] = uint8_t(p.msgid >> 16);
  std::copy_n(p.payload.begin(), len, f.begin() + kHeader);
  const uint16_t crc = frame_crc(f.data() + 1, kHeader - 1 + len, info->crc_extra);
  f[kHeader + len] = uint8_t(crc);
  f[kHeader + len + 1] = uint8_t(crc >> 8);
  return f;
}

void Parser::push(const uint8_t* data, size_t n, std::vector<Packet>& out) {
  buf_.insert(buf_.end(), data, data + n);
  size_t i = 0;
  while (true) {
    while (i < buf_.size() && buf_[i] != kStx) ++i;  // resynchronise
    if (buf_.size() - i < kHeader) break;
    const size_t len = buf_[i + 1];
    const size_t total = kHeader + len + 2 + ((buf_[i + 2] & kSigned) ? 13 : 0);
    if (buf_.size() - i < total) break;
    const uint32_t msgid = uint32_t(buf_[i + 7]) | uint32_t(buf_[i + 8]) << 8 | uint32_t(buf_[i + 9]) << 16;
    const auto info = message_info(msgid);
    if (!info) {
      ++unknown_;  // no CRC_EXTRA to check it with: skip the frame as its length says
      i += total;
      continue;
    }
    const uint16_t want = uint16_t(buf_[i + kHeader + len] | buf_[i + kHeader + len + 1] << 8);
    if (len > info->length || frame_crc(&buf_[i + 1], kHeader - 1 + len, info->crc_extra) != want) {
      ++crc_errors_;
      ++i;  // this 0xFD was not a frame's start, or the frame is damaged: look further
      continue;
    }
    Packet p;
    p.seq = buf_[i + 4];
    p.sysid = buf_[i + 5];
    p.compid = buf_[i + 6];
    p.msgid = msgid;
    p.payload.assign(info->length, 0);
    std::copy_n(buf_.begin() + long(i + kHeader), len, p.payload.begin());
    out.push_back(std::move(p));
    i += total;
  }
  buf_.erase(buf_.begin(), buf_.begin() + long(i));
}

Packet pack(const Heartbeat& m) {
  Packet p = empty(kHeartbeat);
  put(p.payload, 0, m.custom_mode);
  p.payload[4] = m.type;
  p.payload[5] = m.autopilot;
  p.payload[6] = m.base_mode;
  p.payload[7] = m.system_status;
  p.payload[8] = m.mavlink_version;
  return p;
}

Packet pack(const AttitudeMsg& m) {
  Packet p = empty(kAttitude);
  put(p.payload, 0, m.time_boot_ms);
  const float f[6] = {m.roll_rad, m.pitch_rad, m.yaw_rad, m.rollspeed_rad_s, m.pitchspeed_rad_s, m.yawspeed_rad_s};
  for (size_t k = 0; k < 6; ++k) put(p.payload, 4 + 4 * k, f[k]);
  return p;
}

Packet pack(const AttitudeQuaternionMsg& m) {
  Packet p = empty(kAttitudeQuaternion);
  put(p.payload, 0, m.time_boot_ms);
  for (size_t k = 0; k < 4; ++k) put(p.payload, 4 + 4 * k, m.q[k]);
  put(p.payload, 20, m.rollspeed_rad_s);
  put(p.payload, 24, m.pitchspeed_rad_s);
  put(p.payload, 28, m.yawspeed_rad_s);
  return p;  // repr_offset_q (extension) zero: no offset
}

Packet pack(const HighresImuMsg& m) {
  Packet p = empty(kHighresImu);
  put(p.payload, 0, m.time_usec);
  const float f[6] = {m.xacc, m.yacc, m.zacc, m.xgyro_rad_s, m.ygyro_rad_s, m.zgyro_rad_s};
  for (size_t k = 0; k < 6; ++k) put(p.payload, 8 + 4 * k, f[k]);
  put(p.payload, 60, m.fields_updated);
  return p;
}

Packet pack(const ScaledImuMsg& m) {
  Packet p = empty(kScaledImu);
  put(p.payload, 0, m.time_boot_ms);
  put(p.payload, 10, m.xgyro_mrad_s);
  put(p.payload, 12, m.ygyro_mrad_s);
  put(p.payload, 14, m.zgyro_mrad_s);
  return p;
}

Packet pack(const GlobalPositionIntMsg& m) {
  Packet p = empty(kGlobalPositionInt);
  put(p.payload, 0, m.time_boot_ms);
  put(p.payload, 4, m.lat_e7);
  put(p.payload, 8, m.lon_e7);
  put(p.payload, 12, m.alt_mm);
  put(p.payload, 16, m.relative_alt_mm);
  return p;
}

Packet pack(const AltitudeMsg& m) {
  Packet p = empty(kAltitude);
  put(p.payload, 0, m.time_usec);
  put(p.payload, 12, m.altitude_amsl_m);
  put(p.payload, 20, m.altitude_relative_m);
  return p;
}

Packet pack(const TimesyncMsg& m) {
  Packet p = empty(kTimesync);
  put(p.payload, 0, m.tc1);
  put(p.payload, 8, m.ts1);
  return p;
}

std::optional<Heartbeat> as_heartbeat(const Packet& p) {
  if (!is(p, kHeartbeat)) return std::nullopt;
  Heartbeat m;
  m.custom_mode = get<uint32_t>(p.payload, 0);
  m.type = p.payload[4];
  m.autopilot = p.payload[5];
  m.base_mode = p.payload[6];
  m.system_status = p.payload[7];
  m.mavlink_version = p.payload[8];
  return m;
}

std::optional<AttitudeMsg> as_attitude(const Packet& p) {
  if (!is(p, kAttitude)) return std::nullopt;
  AttitudeMsg m;
  m.time_boot_ms = get<uint32_t>(p.payload, 0);
  m.roll_rad = get<float>(p.payload, 4);
  m.pitch_rad = get<float>(p.payload, 8);
  m.yaw_rad = get<float>(p.payload, 12);
  m.rollspeed_rad_s = get<float>(p.payload, 16);
  m.pitchspeed_rad_s = get<float>(p.payload, 20);
  m.yawspeed_rad_s = get<float>(p.payload, 24);
  return m;
}

std::optional<HighresImuMsg> as_highres_imu(const Packet& p) {
  if (!is(p, kHighresImu)) return std::nullopt;
  HighresImuMsg m;
  m.time_usec = get<uint64_t>(p.payload, 0);
  m.xacc = get<float>(p.payload, 8);
  m.yacc = get<float>(p.payload, 12);
  m.zacc = get<float>(p.payload, 16);
  m.xgyro_rad_s = get<float>(p.payload, 20);
  m.ygyro_rad_s = get<float>(p.payload, 24);
  m.zgyro_rad_s = get<float>(p.payload, 28);
  m.fields_updated = get<uint16_t>(p.payload, 60);
  return m;
}

std::optional<ScaledImuMsg> as_scaled_imu(const Packet& p) {
  if (!is(p, kScaledImu)) return std::nullopt;
  ScaledImuMsg m;
  m.time_boot_ms = get<uint32_t>(p.payload, 0);
  m.xgyro_mrad_s = get<int16_t>(p.payload, 10);
  m.ygyro_mrad_s = get<int16_t>(p.payload, 12);
  m.zgyro_mrad_s = get<int16_t>(p.payload, 14);
  return m;
}

std::optional<GlobalPositionIntMsg> as_global_position_int(const Packet& p) {
  if (!is(p, kGlobalPositionInt)) return std::nullopt;
  GlobalPositionIntMsg m;
  m.time_boot_ms = get<uint32_t>(p.payload, 0);
  m.lat_e7 = get<int32_t>(p.payload, 4);
  m.lon_e7 = get<int32_t>(p.payload, 8);
  m.alt_mm = get<int32_t>(p.payload, 12);
  m.relative_alt_mm = get<int32_t>(p.payload, 16);
  return m;
}

std::optional<AltitudeMsg> as_altitude(const Packet& p) {
  if (!is(p, kAltitude)) return std::nullopt;
  AltitudeMsg m;
  m.time_usec = get<uint64_t>(p.payload, 0);
  m.altitude_amsl_m = get<float>(p.payload, 12);
  m.altitude_relative_m = get<float>(p.payload, 20);
  return m;
}

std::optional<TimesyncMsg> as_timesync(const Packet& p) {
  if (!is(p, kTimesync)) return std::nullopt;
  return TimesyncMsg{get<int64_t>(p.payload, 0), get<int64_t>(p.payload, 8)};
}

std::array<float, 4> quaternion_from_euler(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll / 2), sr = std::sin(roll / 2), cp = std::cos(pitch / 2), sp = std::sin(pitch / 2),
               cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  return {float(cr * cp * cy + sr * sp * sy), float(sr * cp * cy - cr * sp * sy), float(cr * sp * cy + sr * cp * sy),
          float(cr * cp * sy - sr * sp * cy)};
}

}  // namespace horizon::mavlink
