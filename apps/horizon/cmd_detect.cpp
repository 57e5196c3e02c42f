// horizon detect INPUT... : one row per frame in the CSV contract.
#include "commands.hpp"
#include "common.hpp"

#include "horizon/io.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace fs = std::filesystem;

namespace horizon::cli {

namespace {
struct DetectArgs {
  std::vector<std::string> inputs;
  std::string out = "-";
  std::string overlay_dir;
  double fps = 0;
  CommonArgs common;
};

int run_detect(const DetectArgs& a) {
  Pipeline pipe(make_pipeline_options(a.common));
  if (!a.overlay_dir.empty()) fs::create_directories(a.overlay_dir);
  std::vector<std::string> cols = contract_columns();
  cols.insert(cols.end(), {"file", "t_s", "roll_paper_deg", "pitch_paper_deg", "reason", "error"});
  RowWriter writer(a.out, cols);
  FrameSource source(a.inputs, a.fps);
  Progress progress(a.common.quiet, "detect");
  Frame f;
  int n = 0, failed = 0;
  while (source.next(f)) {
    std::unique_ptr<FrameResult> r;
    std::string error = f.error;
    if (error.empty()) {
      try {
        r = std::make_unique<FrameResult>(pipe.process(f.bgr));
      } catch (const Error& e) {
        error = f.source + " frame " + std::to_string(f.index) + ": " + e.what();
      }
    }
    if (!error.empty()) {
      ++failed;
      std::fprintf(stderr, "horizon detect: %s\n", error.c_str());
    }
    auto v = contract_values(f, r.get());
    const bool att = r && r->has_attitude;
    v.push_back(f.file);
    v.push_back(f.t_s >= 0 ? format_number(f.t_s, 6) : "");
    v.push_back(att ? format_number(r->attitude_paper.roll_deg, 3) : "");
    v.push_back(att ? format_number(r->attitude_paper.pitch_deg, 3) : "");
    v.push_back(r ? r->detection.reason : "");
    v.push_back(error);
    writer.write(v);
    if (r && !a.overlay_dir.empty()) {
      const std::string stem = f.file.empty() ? fs::path(f.source).stem().string() : fs::path(f.file).stem().string();
      char name[32];
      std::snprintf(name, sizeof name, "_%06d.jpg", f.index);
      cv::imwrite((fs::path(a.overlay_dir) / (stem + name)).string(), draw_overlay(f.bgr, *r));
    }
    progress.update(++n, 0);
  }
  progress.finish();
  writer.flush();
  if (failed) std::fprintf(stderr, "horizon detect: %d of %d frames failed\n", failed, n);
  return failed ? 1 : 0;
}
}  // namespace

Runner add_detect(CLI::App& app) {
  auto args = std::make_shared<DetectArgs>();
  CLI::App* c = app.add_subcommand("detect", "Detect the horizon and attitude in images, folders or videos");
  c->add_option("inputs", args->inputs, "Image files, folders (images in name order) or videos")->required();
  c->add_option("--out,-o", args->out, "Output: FILE.csv, FILE.jsonl or - for CSV on stdout")->capture_default_str();
  c->add_option("--overlay", args->overlay_dir, "Write an overlay image per frame into this folder");
  c->add_option("--fps", args->fps, "Frame rate for timestamps of folders (and to override a video's)");
  add_common_options(c, args->common);
  return [args] { return run_detect(*args); };
}

}  // namespace horizon::cli
