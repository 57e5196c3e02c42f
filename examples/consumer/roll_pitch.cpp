// Video (or folder, or image) in, roll and pitch out:  roll_pitch INPUT [CAMERA.yaml]
#include <horizon/frame_source.hpp>
#include <horizon/pipeline.hpp>
#include <horizon/version.hpp>

#include <cstdio>

int main(int argc, char** argv) try {
  if (argc < 2)
    return std::fprintf(stderr, "roll_pitch %s: usage: roll_pitch INPUT [CAMERA.yaml]\n", HORIZON_VERSION), 2;
  horizon::PipelineOptions options;
  if (argc > 2) options.camera = horizon::CameraModel::from_yaml(argv[2]);
  horizon::Pipeline pipeline(options);
  horizon::FrameSource source({argv[1]});
  horizon::Frame frame;
  horizon::FrameResult r;
  std::printf("frame,roll_deg,pitch_deg,confidence,reason\n");
  while (source.next(frame)) {
    if (!frame.error.empty()) {
      std::fprintf(stderr, "%s\n", frame.error.c_str());
      continue;
    }
    pipeline.process_into(frame.bgr, nullptr, r);
    if (r.has_attitude)
      std::printf("%d,%.3f,%.3f,%.3f,\n", frame.index, r.attitude.roll_deg, r.attitude.pitch_deg,
                  r.detection.confidence);
    else
      std::printf("%d,,,,%s\n", frame.index, r.detection.reason.c_str());
  }
} catch (const horizon::Error& e) { return std::fprintf(stderr, "roll_pitch: %s\n", e.what()), 2; }
