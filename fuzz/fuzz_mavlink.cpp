// The MAVLink v2 parser on arbitrary bytes, pushed in two pieces: every packet it gives is a
// message it knows, its payload zero-extended to the message's length, and it re-encodes.
#include "fuzz_util.hpp"

#include "horizon/mavlink.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace horizon::mavlink;
  Parser parser;
  std::vector<Packet> packets;
  const size_t half = size / 2;
  parser.push(data, half, packets);
  parser.push(data + half, size - half, packets);
  for (const Packet& p : packets) {
    const std::optional<MessageInfo> info = message_info(p.msgid);
    FUZZ_CHECK(info.has_value());
    FUZZ_CHECK(p.payload.size() == info->length);
    const std::vector<uint8_t> frame = encode(p);
    std::vector<Packet> again;
    Parser().push(frame.data(), frame.size(), again);
    FUZZ_CHECK(again.size() == 1 && again[0].payload == p.payload && again[0].msgid == p.msgid);
  }
  return 0;
}
