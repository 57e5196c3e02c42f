// Helpers shared by the tests: rendered scenes with exact truth, temporary folders.
#pragma once

#include "horizon/csv.hpp"
#include "horizon/error.hpp"
#include "horizon/sim.hpp"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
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

// The contract on every table the tool writes (detect rows, filtered rows, heading batches,
// eval and simulate tables): each row as wide as the header (or narrower, never wider), every
// number finite, roll columns in (−180, 180], pitch columns in [−90, 90], heading in [0, 360).
// Text that is not a number (paths, reasons) is left alone. Returns the numbers checked.
inline int expect_sane_csv(const std::string& path) {
  CsvTable t;
  try {
    t = read_csv(path, "table");
  } catch (const Error& e) {
    ADD_FAILURE() << e.what();
    return 0;
  }
  auto ends_with = [](const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
  };
  int checked = 0;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    EXPECT_LE(t.rows[i].size(), t.header.size()) << path << ": line " << t.line[i] << " is wider than the header";
    for (size_t c = 0; c < t.rows[i].size() && c < t.header.size(); ++c) {
      const std::string& v = t.rows[i][c];
      const std::string& name = t.header[c];
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || end != v.c_str() + v.size()) continue;  // text
      ++checked;
      if (!std::isfinite(x)) {
        ADD_FAILURE() << path << ": line " << t.line[i] << ": " << name << " = " << v << " is not finite";
        continue;
      }
      if (!ends_with(name, "_deg")) continue;
      const bool roll = name.find("roll") != std::string::npos, pitch = name.find("pitch") != std::string::npos;
      const bool heading = name.find("heading") != std::string::npos && name.find("sigma") == std::string::npos;
      const bool in_range =
          (!roll || (x > -180 && x <= 180)) && (!pitch || (x >= -90 && x <= 90)) && (!heading || (x >= 0 && x < 360));
      EXPECT_TRUE(in_range) << path << ": line " << t.line[i] << ": " << name << " = " << v << " is out of range";
    }
  }
  return checked;
}

// expect_sane_csv on every .csv under `dir` that the tool wrote: files a test wrote as a bad
// input are named bad_*.csv and left out.
inline int expect_sane_outputs(const std::filesystem::path& dir) {
  int checked = 0;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    const std::filesystem::path& p = it->path();
    if (p.extension() == ".csv" && p.filename().string().rfind("bad_", 0) != 0 && it->is_regular_file())
      checked += expect_sane_csv(p.string());
  }
  return checked;
}

// A folder of its own for a test, removed at the end, after every table in it has been checked
// (expect_sane_outputs): every CSV the suite writes is held to the output contract.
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
    expect_sane_outputs(path);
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
