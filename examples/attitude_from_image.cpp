// Roll and pitch from one image, as an application embeds Horizon:
//   attitude_from_image [IMAGE [CAMERA.yaml]]
// Without an image it renders one with a known attitude (roll 12°, pitch −4°) and checks the
// result against it, so that it runs anywhere. The default scene has haze, which lowers the
// visible edge a little below the true horizon: hence the looser pitch tolerance.
#include <horizon/frame_source.hpp>  // read_image_bgr8 (target horizon_io)
#include <horizon/pipeline.hpp>      // Pipeline: detector + camera model → roll, pitch
#include <horizon/sim.hpp>           // render_forward (target horizon_sim), for the built-in frame

#include <cmath>
#include <cstdio>

int main(int argc, char** argv) {
  horizon::PipelineOptions options;  // GHLD, default preset, pinhole attitude, 73.3° lens
  cv::Mat frame;
  horizon::Attitude truth;
  try {
    if (argc > 2) options.camera = horizon::CameraModel::from_yaml(argv[2]);
    if (argc > 1) {
      frame = horizon::read_image_bgr8(argv[1]);
    } else {
      truth = {12.0, -4.0};
      const auto camera = horizon::CameraModel::from_hfov({480, 300}, options.hfov_deg);
      frame = horizon::render_forward(camera, truth, 0.0, {0, 0}, horizon::SceneParams{}).bgr;
    }
    horizon::Pipeline pipeline(options);
    const horizon::FrameResult r = pipeline.process(frame);
    if (!r.has_attitude) {
      std::printf("no horizon: %s (%s)\n", r.detection.reason.c_str(), horizon::reason_name(r.detection.reason_code));
      return 1;
    }
    std::printf("roll %.2f°  pitch %.2f°  confidence %.2f\n", r.attitude.roll_deg, r.attitude.pitch_deg,
                r.detection.confidence);
    if (argc > 1) return 0;
    const bool close = std::fabs(r.attitude.roll_deg - truth.roll_deg) < 0.5 &&
                       std::fabs(r.attitude.pitch_deg - truth.pitch_deg) < 1.0;
    std::printf("rendered truth: roll %.2f°  pitch %.2f°  %s\n", truth.roll_deg, truth.pitch_deg, close ? "ok" : "OFF");
    return close ? 0 : 1;
  } catch (const horizon::Error& e) {  // bad options, an unreadable file, a camera file that does not fit
    std::fprintf(stderr, "attitude_from_image: %s\n", e.what());
    return 2;
  }
}
