// horizon demo : the built-in default job. Renders a short flight, detects the horizon in every
// frame, prints roll/pitch errors against the truth, writes the attitude CSV and an overlay video.
#include "commands.hpp"
#include "common.hpp"

#include "horizon/eval.hpp"
#include "horizon/frame_source.hpp"
#include "horizon/overlay.hpp"
#include "horizon/sim.hpp"
#include "horizon/writer.hpp"

#include <opencv2/videoio.hpp>

#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace horizon::cli {

namespace {
struct DemoArgs {
  std::string out_dir = "out/demo";
  int frames = 90;
  uint64_t seed = 7;
  CommonArgs common;
};

int run_demo(const DemoArgs& a) {
  fs::create_directories(a.out_dir);
  const cv::Size size(480, 300);
  const CameraModel cam = CameraModel::from_hfov(size, a.common.hfov_deg);
  cam.write_camera_info((fs::path(a.out_dir) / "camera.yaml").string());
  SceneParams scene;
  PipelineOptions po = make_pipeline_options(a.common);
  po.camera = cam;
  // The flight's height, as a vehicle's telemetry gives it: the dip of the round Earth's horizon
  // is corrected (--altitude overrides it).
  if (!po.altitude_m) po.altitude_m = scene.altitude_m;
  Pipeline pipe(po);

  FlightOptions fo;
  fo.frames = a.frames;
  fo.seed = a.seed;
  std::vector<cv::Point2d> ne;
  const auto truth = flight_trajectory(fo, &ne);

  std::vector<std::string> cols = contract_columns();
  cols.insert(cols.end(), {"t_s", "roll_true_deg", "pitch_true_deg"});
  const std::string csv = (fs::path(a.out_dir) / "attitude.csv").string();
  RowWriter writer(csv, cols);
  const std::string video = (fs::path(a.out_dir) / "overlay.avi").string();
  cv::VideoWriter vw(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fo.fps, size);
  Progress progress(a.common.quiet, "demo");

  std::vector<AttitudeSample> samples;
  std::vector<double> ms;
  int detected = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    scene.seed = a.seed;  // one world for the whole flight
    const RenderedFrame fr = render_forward(cam, truth[i].attitude, truth[i].yaw_deg, ne[i], scene);
    const FrameResult r = pipe.process(fr.bgr);
    Frame f;
    f.source = "demo";
    f.index = int(i);
    auto v = contract_values(f, &r);
    v.push_back(format_number(truth[i].t_s, 4));
    v.push_back(format_number(truth[i].attitude.roll_deg, 3));
    v.push_back(format_number(truth[i].attitude.pitch_deg, 3));
    writer.write(v);
    if (r.has_attitude) {
      samples.push_back({r.attitude, truth[i].attitude});
      ++detected;
    }
    ms.push_back(r.ms);
    if (vw.isOpened()) {
      char cap[96];
      std::snprintf(cap, sizeof cap, "truth roll %.1f pitch %.1f", truth[i].attitude.roll_deg,
                    truth[i].attitude.pitch_deg);
      vw.write(draw_overlay(fr.bgr, r, cap));
    }
    progress.update(int(i) + 1, int(truth.size()));
  }
  progress.finish();
  const auto st = attitude_error_stats(samples);
  std::printf("horizon demo: %zu rendered frames at %dx%d, horizon found in %d\n", truth.size(), size.width,
              size.height, detected);
  std::printf("  roll  error: RMSE %.3f°  bias %+.3f°  max %.3f°\n", st.roll_rmse, st.roll_bias, st.roll_max);
  std::printf("  pitch error: RMSE %.3f°  bias %+.3f°  max %.3f°\n", st.pitch_rmse, st.pitch_bias, st.pitch_max);
  std::printf("  detection time: median %.3f ms\n", median_of(ms));
  std::printf("  attitude CSV: %s\n  overlay video: %s\n", csv.c_str(),
              vw.isOpened() ? video.c_str() : "(not written: no encoder)");
  return detected == int(truth.size()) ? 0 : 1;
}
}  // namespace

Runner add_demo(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* c = app.add_subcommand("demo", "Render a short flight, detect, and compare with the truth");
  c->add_option("--out,-o", a->out_dir, "Output folder")->capture_default_str();
  c->add_option("--frames,-n", a->frames, "Frames to render (30 fps)")->capture_default_str();
  c->add_option("--seed", a->seed, "Random seed of the flight and the world")->capture_default_str();
  add_common_options(c, a->common);
  return [a] { return run_demo(*a); };
}

}  // namespace horizon::cli
