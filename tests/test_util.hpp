// Helpers shared by the tests: rendered scenes with exact truth, temporary folders.
#pragma once

#include "horizon/sim.hpp"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace horizon::test {

// A clean, noise-free scene (no clouds, no haze) so the visible edge is the true horizon.
inline SceneParams clean_scene(uint64_t seed = 1) {
  SceneParams s;
  s.visibility_m = 0;
  s.cloud_cover = 0;
  s.noise_sigma = 0;
  s.seed = seed;
  return s;
}

inline CameraModel test_camera(cv::Size size = {480, 300}, double hfov = 73.3) {
  return CameraModel::from_hfov(size, hfov);
}

// The shared folder beside the project (or $HORIZON_SHARED).
inline std::filesystem::path shared_dir() {
  if (const char* e = std::getenv("HORIZON_SHARED")) return e;
  return HORIZON_SHARED_DIR;
}

// 255 on the positive side of `l`, 0 elsewhere (pixel centres tested).
inline cv::Mat half_plane_mask(cv::Size s, const Line& l) {
  cv::Mat m(s, CV_8U);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) m.at<uint8_t>(y, x) = l.signed_distance({double(x), double(y)}) > 0 ? 255 : 0;
  return m;
}

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name) {
    path = std::filesystem::temp_directory_path() /
           ("horizon_test_" + name + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            std::to_string(reinterpret_cast<uintptr_t>(this)));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

// A UDP port on 127.0.0.1 that nothing holds now (−1 when none can be had).
inline int free_udp_port() {
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  const bool ok = s >= 0 && bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  getsockname(s, reinterpret_cast<sockaddr*>(&a), &n) == 0;
  if (s >= 0) close(s);
  return ok ? ntohs(a.sin_port) : -1;
}

}  // namespace horizon::test
