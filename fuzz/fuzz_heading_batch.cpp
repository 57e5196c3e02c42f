// `horizon heading --batch`: every row gets an output row (a heading, or a reason), and the run
// throws nothing but horizon::Error. Rows may name `sky.png`, a rendered 32×24 polarizer mosaic
// beside the batch file, so that rows reach the Stokes analysis and the heading fit.
#include "fuzz_util.hpp"

#include "heading.hpp"

#include "horizon/error.hpp"
#include "horizon/polar.hpp"
#include "horizon/sim.hpp"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <vector>

namespace {
using namespace horizon;

void write_sky(const std::string& folder) {
  const CameraModel cam = sky_camera_from_hfov({32, 24}, 90);
  const PolarizerImages sky = render_polarized_sky(cam, SunPosition{120, 40}, 30, Attitude{5, -3});
  cv::imwrite(folder + "/sky.png", sky.mosaic);
  for (const auto& [name, img] :
       {std::pair{"i0.png", sky.i0}, {"i45.png", sky.i45}, {"i90.png", sky.i90}, {"i135.png", sky.i135}})
    cv::imwrite(folder + "/" + name, img);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz::write_input("batch.csv", data, size);
  static const bool sky_written = (write_sky(std::filesystem::path(path).parent_path().string()), true);
  (void)sky_written;
  cli::HeadingArgs a;
  a.batch = path;
  a.out = "/dev/null";
  for (const char* model : {"erfa", "paper"}) {
    a.sun_model = model;
    try {
      const int status = cli::run_heading(a);
      FUZZ_CHECK(status == 0 || status == 1);
    } catch (const Error& e) { FUZZ_CHECK(std::string(e.what()).find(path) != std::string::npos); }
  }
  return 0;
}
