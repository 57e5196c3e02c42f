// Live inputs: a GStreamer pipeline, a UDP stream served on the loopback address by ffmpeg, and
// --realtime. Every process is started and stopped by the test itself (`timeout` bounds each).
#include "horizon/frame_source.hpp"
#include "test_util.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

using namespace horizon;
namespace fs = std::filesystem;

namespace {
int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// The rows of a CSV with a header, as column → value maps.
std::vector<std::map<std::string, std::string>> read_rows(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::string> head;
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char c : line) {
      if (c == '"')
        quoted = !quoted;
      else if (c == ',' && !quoted)
        cells.push_back(std::exchange(cell, {}));
      else
        cell += c;
    }
    cells.push_back(cell);
    if (head.empty()) {
      head = cells;
      continue;
    }
    std::map<std::string, std::string> r;
    for (size_t i = 0; i < head.size() && i < cells.size(); ++i) r[head[i]] = cells[i];
    rows.push_back(r);
  }
  return rows;
}

// Whether a socket is bound to UDP `port` (the receiver, once FFmpeg has opened it), read from
// /proc/net/udp so that the check never holds the port itself.
bool udp_port_held(int port) {
  std::ifstream in("/proc/net/udp");
  char hex[8];
  std::snprintf(hex, sizeof hex, ":%04X ", port);
  for (std::string line; std::getline(in, line);)
    if (line.find(hex) != std::string::npos) return true;
  return false;
}

// Waits (up to 20 s) for the receiver to bind its port, so that no packet is sent before.
bool wait_for_receiver(int port) {
  for (int i = 0; i < 400; ++i) {
    if (udp_port_held(port)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

bool have_ffmpeg() { return sh("command -v ffmpeg > /dev/null 2>&1") == 0; }
}  // namespace

TEST(Live, InputsAreClassifiedByTheirForm) {
  test::TempDir d("classify");
  EXPECT_EQ(FrameSource::classify(d.path.string()), InputKind::kFolder);
  EXPECT_EQ(FrameSource::classify("0"), InputKind::kCamera);
  EXPECT_EQ(FrameSource::classify("rtsp://127.0.0.1:8554/live"), InputKind::kStream);
  EXPECT_EQ(FrameSource::classify("udp://127.0.0.1:5600"), InputKind::kStream);
  EXPECT_EQ(FrameSource::classify("videotestsrc ! videoconvert ! appsink"), InputKind::kPipeline);
  EXPECT_EQ(FrameSource::classify((d.path / "absent.png").string()), InputKind::kMissing);
  // A video whose extension says nothing is opened by trying: an MJPG AVI named .h264.
  const fs::path clip = d.path / "clip.h264";
  {
    cv::VideoWriter vw((d.path / "clip.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, {32, 24});
    ASSERT_TRUE(vw.isOpened());
    for (int i = 0; i < 4; ++i) vw.write(cv::Mat(24, 32, CV_8UC3, cv::Scalar(40 * i, 40 * i, 40 * i)));
  }
  fs::rename(d.path / "clip.avi", clip);
  EXPECT_EQ(FrameSource::classify(clip.string()), InputKind::kVideoFile);
  FrameSource src({clip.string(), "no-such-camera-or-file"});
  Frame f;
  int frames = 0;
  std::string last_error;
  while (src.next(f)) {
    if (f.error.empty())
      ++frames;
    else
      last_error = f.error;
  }
  EXPECT_EQ(frames, 4);
  EXPECT_NE(last_error.find("no such file or folder"), std::string::npos) << last_error;
}

TEST(Live, AGStreamerPipelineGivesEveryFrame) {
  if (!cv::VideoCapture("videotestsrc num-buffers=1 ! videoconvert ! appsink", cv::CAP_GSTREAMER).isOpened())
    GTEST_SKIP() << "GStreamer's videotestsrc is not installed (Debian: gstreamer1.0-plugins-base)";
  test::TempDir d("gst");
  const fs::path out = d.path / "rows.csv";
  const int rc = sh("timeout 60 " + std::string(HORIZON_CLI) +
                    " detect 'videotestsrc num-buffers=90 ! video/x-raw,width=320,height=200 ! videoconvert ! "
                    "appsink' -q --out " +
                    out.string());
  EXPECT_EQ(rc, 0);
  const auto rows = read_rows(out);
  ASSERT_EQ(rows.size(), 90u);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].at("frame"), std::to_string(i));
    EXPECT_TRUE(rows[i].at("error").empty()) << rows[i].at("error");
    EXPECT_FALSE(rows[i].at("latency_ms").empty());
  }
}

// A rendered flight streamed over UDP on the loopback address (H.264 RGB, lossless, MPEG-TS, at
// its frame rate) gives the attitudes of the same frames read from the folder.
TEST(Live, AUdpLoopbackStreamGivesTheFilesAttitudes) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg (the stream's sender) is not installed (Debian: ffmpeg)";
  test::TempDir d("udp");
  const std::string cli = HORIZON_CLI;
  ASSERT_EQ(sh(cli + " simulate " + (d.path / "flt").string() + " --flight --frames 45 > /dev/null"), 0);
  const std::string cam = " --camera " + (d.path / "flt" / "camera.yaml").string();
  ASSERT_EQ(
      sh(cli + " detect " + (d.path / "flt" / "images").string() + cam + " -q -o " + (d.path / "file.csv").string()),
      0);
  const int port = test::free_udp_port();
  ASSERT_GT(port, 0);
  const std::string url = "udp://127.0.0.1:" + std::to_string(port);
  int receiver_rc = -1;
  std::thread receiver([&] {  // listening before the sender starts; ends 2 s after the last packet
    receiver_rc = sh("timeout 60 " + cli + " detect '" + url + "?timeout=2000000'" + cam + " -q -o " +
                     (d.path / "udp.csv").string() + " 2> " + (d.path / "udp.err").string());
  });
  ASSERT_TRUE(wait_for_receiver(port)) << "the receiver never bound " << url;
  const int sender_rc =
      sh("timeout 60 ffmpeg -loglevel error -re -framerate 30 -i " +
         (d.path / "flt" / "images" / "frame_%06d.png").string() +
         " -c:v libx264rgb -qp 0 -g 1 -preset ultrafast -tune zerolatency -f mpegts '" + url + "?pkt_size=1316'");
  receiver.join();
  ASSERT_EQ(sender_rc, 0);
  EXPECT_EQ(receiver_rc, 0);
  const auto file = read_rows(d.path / "file.csv"), udp = read_rows(d.path / "udp.csv");
  ASSERT_EQ(file.size(), 45u);
  ASSERT_GE(udp.size(), 43u) << "at most two frames may be lost on the loopback";
  // A frame lost on the way shifts the rows after it: each stream row is matched to a file row at
  // most `lost` places further on, in order. A datagram dropped inside a frame (a loaded machine)
  // damages that frame instead, and its row matches none: at most two may.
  const size_t lost = file.size() - udp.size();
  int compared = 0, damaged = 0;
  size_t j = 0;
  for (size_t i = 0; i < udp.size(); ++i, ++j) {
    if (udp[i].at("roll_deg").empty()) continue;
    auto near = [&](size_t k) {
      return !file[k].at("roll_deg").empty() &&
             std::fabs(std::stod(udp[i].at("roll_deg")) - std::stod(file[k].at("roll_deg"))) <= 0.05 &&
             std::fabs(std::stod(udp[i].at("pitch_deg")) - std::stod(file[k].at("pitch_deg"))) <= 0.05;
    };
    size_t k = j;
    while (k < file.size() && k <= i + lost && !near(k)) ++k;
    if (k >= file.size() || !near(k)) {
      ++damaged;
      if (damaged > 2)
        ADD_FAILURE() << "stream row " << i << ": roll " << udp[i].at("roll_deg") << " matches no file row from " << j;
      continue;
    }
    j = k;
    ++compared;
  }
  EXPECT_LE(damaged, 2);
  EXPECT_GE(compared, 40);
}

// --realtime on a live stream: rows in frame order, indices that may skip (frames dropped when
// the detector is behind), and the latency of every row.
TEST(Live, RealtimeKeepsTheNewestFrameAndReportsLatency) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg (the stream's sender) is not installed (Debian: ffmpeg)";
  test::TempDir d("realtime");
  const std::string cli = HORIZON_CLI;
  ASSERT_EQ(sh(cli + " simulate " + (d.path / "flt").string() + " --flight --frames 30 > /dev/null"), 0);
  const int port = test::free_udp_port();
  const std::string url = "udp://127.0.0.1:" + std::to_string(port);
  std::thread receiver([&] {
    sh("timeout 60 " + cli + " detect '" + url + "?timeout=2000000' --realtime -q -o " + (d.path / "rt.csv").string());
  });
  ASSERT_TRUE(wait_for_receiver(port)) << "the receiver never bound " << url;
  sh("timeout 60 ffmpeg -loglevel error -re -framerate 30 -i " +
     (d.path / "flt" / "images" / "frame_%06d.png").string() +
     " -c:v libx264rgb -qp 0 -g 1 -preset ultrafast -tune zerolatency -f mpegts '" + url + "?pkt_size=1316'");
  receiver.join();
  const auto rows = read_rows(d.path / "rt.csv");
  // A slow build (the sanitizers', on a loaded machine) keeps only a few frames of the stream's
  // second, which is the point of --realtime; three are enough to see them in order.
  ASSERT_GE(rows.size(), 3u);
  int last = -1;
  for (const auto& r : rows) {
    const int i = std::stoi(r.at("frame"));
    EXPECT_GT(i, last);
    last = i;
    ASSERT_FALSE(r.at("latency_ms").empty());
    EXPECT_GE(std::stod(r.at("latency_ms")), 0.0);
  }
}
