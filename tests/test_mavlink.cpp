// The MAVLink v2 codec: frames, CRC, truncation, resynchronisation, and the link over loopback
// UDP. Interoperability with an independent implementation is tests/mavlink/run_test.sh.
#include "horizon/error.hpp"
#include "horizon/mavlink.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>

using namespace horizon;
using namespace horizon::mavlink;

namespace {

std::vector<Packet> parse(const std::vector<uint8_t>& bytes, Parser& parser) {
  std::vector<Packet> out;
  parser.push(bytes.data(), bytes.size(), out);
  return out;
}
}  // namespace

// The X.25 CRC's check value (CRC-16/MCRF4XX of "123456789" is 0x6F91).
TEST(Mavlink, CrcMatchesTheStandardCheckValue) {
  uint16_t crc = 0xFFFF;
  for (char c : std::string("123456789")) crc = crc_accumulate(uint8_t(c), crc);
  EXPECT_EQ(crc, 0x6F91);
}

TEST(Mavlink, AttitudeRoundTripsAndTrailingZerosAreCut) {
  AttitudeMsg a;
  a.time_boot_ms = 123456;
  a.roll_rad = 0.25f;
  a.pitch_rad = -0.125f;
  Packet p = pack(a);
  p.sysid = 7;
  p.compid = 191;
  p.seq = 42;
  const auto bytes = encode(p);
  // yaw and the three rates are 0: 16 payload bytes remain of 28.
  ASSERT_EQ(bytes.size(), 10u + 12u + 2u);
  EXPECT_EQ(bytes[0], 0xFD);
  EXPECT_EQ(bytes[1], 12);
  Parser parser;
  const auto out = parse(bytes, parser);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].sysid, 7);
  EXPECT_EQ(out[0].compid, 191);
  EXPECT_EQ(out[0].seq, 42);
  const auto back = as_attitude(out[0]);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->time_boot_ms, 123456u);
  EXPECT_FLOAT_EQ(back->roll_rad, 0.25f);
  EXPECT_FLOAT_EQ(back->pitch_rad, -0.125f);
  EXPECT_EQ(back->yaw_rad, 0.0f);
  EXPECT_FALSE(as_heartbeat(out[0]));
}

TEST(Mavlink, GarbageIsSkippedAndADamagedFrameIsCountedNotDelivered) {
  HighresImuMsg m;
  m.time_usec = 1'500'000;
  m.xgyro_rad_s = 0.5f;
  m.zgyro_rad_s = -0.25f;
  const auto good = encode(pack(m));
  std::vector<uint8_t> stream = {0x00, 0xFD, 0x13, 0x55};  // noise, with a false start
  stream.insert(stream.end(), good.begin(), good.end());
  auto damaged = good;
  damaged[12] ^= 0x40;
  stream.insert(stream.end(), damaged.begin(), damaged.end());
  stream.insert(stream.end(), good.begin(), good.end());
  Parser parser;
  std::vector<Packet> out;
  for (size_t i = 0; i < stream.size(); i += 7)  // arriving in pieces
    parser.push(stream.data() + i, std::min<size_t>(7, stream.size() - i), out);
  ASSERT_EQ(out.size(), 2u);
  for (const auto& p : out) {
    const auto imu = as_highres_imu(p);
    ASSERT_TRUE(imu);
    EXPECT_EQ(imu->time_usec, 1'500'000u);
    EXPECT_FLOAT_EQ(imu->xgyro_rad_s, 0.5f);
    EXPECT_FLOAT_EQ(imu->zgyro_rad_s, -0.25f);
  }
  EXPECT_GE(parser.crc_errors(), 1u);
}

TEST(Mavlink, UnknownMessagesAreSkippedAndRefusedOnEncode) {
  Packet p;
  p.msgid = 4242;
  p.payload = {1, 2, 3};
  EXPECT_THROW(encode(p), Error);
  // A frame of an unknown message (its CRC cannot be checked without its CRC_EXTRA) then a
  // known one.
  std::vector<uint8_t> unknown = {0xFD, 3, 0, 0, 0, 1, 1, 0x92, 0x10, 0, 1, 2, 3, 0xAA, 0xBB};
  const auto hb = encode(pack(Heartbeat{}));
  unknown.insert(unknown.end(), hb.begin(), hb.end());
  Parser parser;
  const auto out = parse(unknown, parser);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(as_heartbeat(out[0]));
  EXPECT_EQ(parser.unknown(), 1u);
}

TEST(Mavlink, QuaternionOfEulerAngles) {
  const auto q = quaternion_from_euler(0.3, -0.2, 1.0);
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  EXPECT_NEAR(w * w + x * x + y * y + z * z, 1.0, 1e-6);
  EXPECT_NEAR(std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)), 0.3, 1e-6);
  EXPECT_NEAR(std::asin(2 * (w * y - z * x)), -0.2, 1e-6);
  EXPECT_NEAR(std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)), 1.0, 1e-6);
}

// Two links on the loopback address: the sender's HEARTBEAT reaches the listener, which answers
// its last sender with an ATTITUDE.
TEST(Mavlink, LinkOverLoopbackUdpAndBadSpecs) {
  const int port = test::free_udp_port();
  ASSERT_GT(port, 0);
  Link listener("udpin:127.0.0.1:" + std::to_string(port), 1, 1);
  EXPECT_FALSE(listener.send(pack(Heartbeat{}))) << "no peer has spoken yet";
  Link sender("udp:127.0.0.1:" + std::to_string(port), 1, 191);
  ASSERT_TRUE(sender.send(pack(Heartbeat{})));
  std::vector<Packet> got;
  for (int i = 0; i < 20 && got.empty(); ++i) listener.receive(got, 100);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(as_heartbeat(got[0]));
  EXPECT_EQ(got[0].compid, 191);
  AttitudeMsg a;
  a.roll_rad = 0.1f;
  ASSERT_TRUE(listener.send(pack(a)));
  got.clear();
  for (int i = 0; i < 20 && got.empty(); ++i) sender.receive(got, 100);
  ASSERT_EQ(got.size(), 1u);
  ASSERT_TRUE(as_attitude(got[0]));
  EXPECT_FLOAT_EQ(as_attitude(got[0])->roll_rad, 0.1f);
  EXPECT_THROW(Link("udp:127.0.0.1", 1, 191), Error);
  EXPECT_THROW(Link("tcp:127.0.0.1:5760", 1, 191), Error);
  EXPECT_THROW(Link("udp:127.0.0.1:99999", 1, 191), Error);
  EXPECT_THROW(Link("serial:/dev/no-such-tty:57600", 1, 191), Error);
}
