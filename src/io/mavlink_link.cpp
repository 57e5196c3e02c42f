// The MAVLink link: a UDP socket (to a peer, or listening) or a raw serial port, framed by the
// codec of mavlink.cpp. POSIX sockets and termios; nothing here blocks longer than asked.
#include "horizon/error.hpp"
#include "horizon/mavlink.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cstring>

namespace horizon::mavlink {

namespace {
enum class Kind { kUdpOut, kUdpIn, kSerial };

struct Spec {
  Kind kind = Kind::kUdpOut;
  std::string host_or_device;
  int port_or_baud = 0;
};

Spec parse_spec(const std::string& s) {
  auto fail = [&](const std::string& why) -> Spec {
    throw Error("--mavlink " + s + ": " + why + " (expected udp:HOST:PORT, udpin:HOST:PORT or serial:DEVICE:BAUD)");
  };
  const size_t a = s.find(':'), b = s.rfind(':');
  if (a == std::string::npos || b == a) return fail("missing fields");
  Spec out;
  const std::string scheme = s.substr(0, a);
  if (scheme == "udp")
    out.kind = Kind::kUdpOut;
  else if (scheme == "udpin")
    out.kind = Kind::kUdpIn;
  else if (scheme == "serial")
    out.kind = Kind::kSerial;
  else
    return fail("unknown link '" + scheme + "'");
  out.host_or_device = s.substr(a + 1, b - a - 1);
  try {
    size_t used = 0;
    out.port_or_baud = std::stoi(s.substr(b + 1), &used);
    if (used != s.size() - b - 1) return fail("the last field is not a number");
  } catch (const std::exception&) { return fail("the last field is not a number"); }
  if (out.kind != Kind::kSerial && (out.port_or_baud <= 0 || out.port_or_baud > 65535))
    return fail("port out of range");
  return out;
}

sockaddr_in resolve(const std::string& host, int port, const std::string& spec) {
  addrinfo hints{}, *res = nullptr;
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res)
    throw Error("--mavlink " + spec + ": cannot resolve host '" + host + "'");
  sockaddr_in a{};
  std::memcpy(&a, res->ai_addr, sizeof a);
  freeaddrinfo(res);
  a.sin_port = htons(uint16_t(port));
  return a;
}

speed_t baud_constant(int baud, const std::string& spec) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: throw Error("--mavlink " + spec + ": unsupported baud rate " + std::to_string(baud));
  }
}

int open_serial(const Spec& sp, const std::string& spec) {
  const int fd = ::open(sp.host_or_device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0)
    throw Error("--mavlink " + spec + ": cannot open " + sp.host_or_device + " (" + std::strerror(errno) + ")");
  termios t{};
  if (tcgetattr(fd, &t) != 0) {
    ::close(fd);
    throw Error("--mavlink " + spec + ": " + sp.host_or_device + " is not a serial port");
  }
  cfmakeraw(&t);
  const speed_t b = baud_constant(sp.port_or_baud, spec);
  cfsetispeed(&t, b);
  cfsetospeed(&t, b);
  t.c_cflag |= CLOCAL | CREAD;
  tcsetattr(fd, TCSANOW, &t);
  return fd;
}
}  // namespace

struct Link::Impl {
  Spec spec;
  int fd = -1;
  sockaddr_in peer{};
  bool have_peer = false;
  uint8_t sysid = 1, compid = 191, seq = 0;
  Parser parser;
};

Link::Link(const std::string& s, uint8_t sysid, uint8_t compid) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.spec = parse_spec(s);
  m.sysid = sysid;
  m.compid = compid;
  if (m.spec.kind == Kind::kSerial) {
    m.fd = open_serial(m.spec, s);
    return;
  }
  m.fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  if (m.fd < 0) throw Error("--mavlink " + s + ": cannot create a UDP socket");
  // Room for a burst of small packets (an IMU at hundreds of hertz while a frame is detected):
  // the kernel counts each datagram's bookkeeping, so the default holds only a few hundred.
  const int want = 4 << 20;
  if (setsockopt(m.fd, SOL_SOCKET, SO_RCVBUFFORCE, &want, sizeof want) != 0)
    setsockopt(m.fd, SOL_SOCKET, SO_RCVBUF, &want, sizeof want);
  const sockaddr_in addr = resolve(m.spec.host_or_device, m.spec.port_or_baud, s);
  if (m.spec.kind == Kind::kUdpIn) {
    if (bind(m.fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      ::close(m.fd);
      throw Error("--mavlink " + s + ": cannot listen there (" + std::strerror(errno) + ")");
    }
  } else {
    m.peer = addr;
    m.have_peer = true;
  }
}

Link::~Link() {
  if (impl_ && impl_->fd >= 0) ::close(impl_->fd);
}

bool Link::send(Packet p) {
  Impl& m = *impl_;
  p.sysid = m.sysid;
  p.compid = m.compid;
  p.seq = m.seq++;
  const std::vector<uint8_t> bytes = encode(p);
  if (m.spec.kind == Kind::kSerial) return ::write(m.fd, bytes.data(), bytes.size()) == ssize_t(bytes.size());
  if (!m.have_peer) return false;
  return sendto(m.fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&m.peer), sizeof m.peer) ==
         ssize_t(bytes.size());
}

void Link::receive(std::vector<Packet>& out, int timeout_ms) {
  Impl& m = *impl_;
  pollfd pfd{m.fd, POLLIN, 0};
  if (poll(&pfd, 1, timeout_ms) <= 0) return;
  uint8_t buf[2048];
  while (true) {
    sockaddr_in from{};
    socklen_t n = sizeof from;
    const ssize_t k = m.spec.kind == Kind::kSerial
                          ? ::read(m.fd, buf, sizeof buf)
                          : recvfrom(m.fd, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &n);
    if (k <= 0) return;
    if (m.spec.kind == Kind::kUdpIn) {  // answer whoever spoke last
      m.peer = from;
      m.have_peer = true;
    }
    m.parser.push(buf, size_t(k), out);
  }
}

const Parser& Link::parser() const { return impl_->parser; }

}  // namespace horizon::mavlink
