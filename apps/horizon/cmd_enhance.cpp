// horizon enhance INPUT... --out DIR : the dehazing front end on its own, with the quality
// figures before and after.
#include "commands.hpp"

#include "horizon/frame_source.hpp"
#include "horizon/hsv.hpp"

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace horizon::cli {

namespace {
struct EnhanceArgs {
  std::vector<std::string> inputs;
  std::string out_dir;
};

int run_enhance(const EnhanceArgs& a) {
  fs::create_directories(a.out_dir);
  FrameSource src(a.inputs);
  Frame f;
  int failed = 0, n = 0;
  std::printf(
      "file,entropy_before,entropy_after,rms_contrast_before,rms_contrast_after,"
      "avg_gradient_before,avg_gradient_after,atmospheric_light_bgr,mean_transmission,ms,out\n");
  while (src.next(f)) {
    ++n;
    if (!f.error.empty()) {
      std::fprintf(stderr, "horizon enhance: %s\n", f.error.c_str());
      ++failed;
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    hsv::DehazeDiagnostics d;
    const cv::Mat out = hsv::dehaze(f.bgr, hsv::DehazeParams{}, &d);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const auto q0 = hsv::image_quality(f.bgr), q1 = hsv::image_quality(out);
    const std::string stem = f.file.empty() ? fs::path(f.source).stem().string() + "_" + std::to_string(f.index)
                                            : fs::path(f.file).stem().string();
    const std::string path = (fs::path(a.out_dir) / (stem + ".png")).string();
    if (!cv::imwrite(path, out)) {
      std::fprintf(stderr, "horizon enhance: %s: cannot write\n", path.c_str());
      ++failed;
      continue;
    }
    std::printf("%s,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f/%.3f/%.3f,%.3f,%.3f,%s\n",
                f.file.empty() ? f.source.c_str() : f.file.c_str(), q0.entropy_bits, q1.entropy_bits, q0.rms_contrast,
                q1.rms_contrast, q0.average_gradient, q1.average_gradient, d.atmospheric_light[0],
                d.atmospheric_light[1], d.atmospheric_light[2], d.mean_transmission, ms, path.c_str());
  }
  if (failed) std::fprintf(stderr, "horizon enhance: %d of %d frames failed\n", failed, n);
  return failed ? 1 : 0;
}
}  // namespace

Runner add_enhance(CLI::App& app) {
  auto a = std::make_shared<EnhanceArgs>();
  CLI::App* c = app.add_subcommand("enhance", "Dehaze images (Retinex + dark channel) and print quality figures");
  c->add_option("inputs", a->inputs, "Image files, folders or videos")->required();
  c->add_option("--out,-o", a->out_dir, "Folder for the enhanced images")->required();
  return [a] { return run_enhance(*a); };
}

}  // namespace horizon::cli
