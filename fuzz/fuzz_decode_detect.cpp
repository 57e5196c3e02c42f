// Image bytes through the CLI's path: the frame source decodes them (size limit, truncation
// warning), the default pipeline detects. Either an error frame with a reason, or a result whose
// every number is finite and in range: a horizon with its attitude, or none with its reason.
#include "fuzz_util.hpp"

#include "horizon/error.hpp"
#include "horizon/frame_source.hpp"
#include "horizon/pipeline.hpp"

#include <opencv2/core/utils/logger.hpp>

#include <cmath>

namespace {
using namespace horizon;

// 256 × 256: larger than every seed, so that the decoders and the detector run on what the
// mutations make of them, small enough that one input takes milliseconds. Larger claims take the
// refusal path, from the header.
constexpr int64_t kMaxPixels = 1 << 16;

void check(const FrameResult& r, const cv::Size size) {
  const Detection& d = r.detection;
  FUZZ_CHECK(d.confidence >= 0 && d.confidence <= 1);
  FUZZ_CHECK(d.has_horizon == r.has_attitude);
  FUZZ_CHECK(d.has_horizon != !d.reason.empty() || d.candidate);
  if (!d.has_horizon && !d.candidate) return;
  const Attitude& a = r.attitude;
  FUZZ_CHECK(std::isfinite(a.roll_deg) && a.roll_deg > -180 && a.roll_deg <= 180);
  FUZZ_CHECK(std::isfinite(a.pitch_deg) && std::fabs(a.pitch_deg) <= 90);
  for (const cv::Point2d& p : {r.p1, r.p2}) {
    FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y));
    FUZZ_CHECK(p.x >= -1 && p.x <= size.width && p.y >= -1 && p.y <= size.height);
  }
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Pipeline pipeline{PipelineOptions{}};
  const std::string path = fuzz::write_input("frame.png", data, size);
  FrameSource source({path});
  source.set_max_pixels(kMaxPixels);
  Frame f;
  FUZZ_CHECK(source.next(f));
  if (!f.error.empty()) {
    FUZZ_CHECK(f.bgr.empty() && f.error.find(path) != std::string::npos);
    return 0;
  }
  FUZZ_CHECK(f.bgr.type() == CV_8UC3 && int64_t(f.bgr.total()) <= kMaxPixels);
  try {
    check(pipeline.process(f.bgr), f.bgr.size());
  } catch (const Error&) {  // a frame too small for the detector: refused, with the reason
  }
  return 0;
}
