// horizon detect INPUT... : one row per frame in the CSV contract.
#include "commands.hpp"
#include "common.hpp"
#include "mavlink_bridge.hpp"

#include "horizon/frame_source.hpp"
#include "horizon/overlay.hpp"
#include "horizon/sensor_log.hpp"
#include "horizon/tracker.hpp"
#include "horizon/writer.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

namespace fs = std::filesystem;

namespace horizon::cli {

namespace {
struct DetectArgs {
  std::vector<std::string> inputs;
  std::string out = "-";
  std::string overlay_dir;
  double fps = 0;
  Filter filter = Filter::kNone;
  int threads = 0;  // 0 = every core
  int64_t max_pixels = kDefaultMaxImagePixels;
  bool timing = false;
  bool realtime = false;  // the newest frame of a live input, frames dropped when behind
  std::string imu_file, telemetry_file;
  KalmanParams kalman;
  MavlinkArgs mavlink;
  CommonArgs common;
};

// --overlay FILE.mp4|.avi|.mkv: one video of every frame's overlay, in frame order, with the
// frame number and time and a legend; any other path is a folder of images.
bool overlay_is_video(const std::string& path) {
  return !path.empty() && FrameSource::is_video_path(path) && !fs::is_directory(path);
}

class OverlayVideo {
 public:
  explicit OverlayVideo(std::string path, double fps) : path_(std::move(path)), fps_(fps > 0 ? fps : 30.0) {}
  void write(const Frame& f, const FrameResult& r) {
    char caption[96];
    std::snprintf(caption, sizeof caption, "frame %d   t %.3f s", f.index, std::max(f.t_s, 0.0));
    cv::Mat ov = draw_overlay(f.bgr, r, caption);
    draw_legend(ov);
    if (!writer_.isOpened()) {
      size_ = ov.size();
      const std::string ext = fs::path(path_).extension().string();
      const int fourcc =
          ext == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
      if (!writer_.open(path_, cv::CAP_FFMPEG, fourcc, fps_, size_))
        throw Error(path_ + ": cannot write the overlay video (FFmpeg cannot open it for writing)");
    }
    if (ov.size() != size_) cv::resize(ov, ov, size_);  // a later input of another size
    writer_.write(ov);
  }

 private:
  std::string path_;
  double fps_;
  cv::Size size_;
  cv::VideoWriter writer_;
};

// STEM_INDEX.jpg in the overlay folder; with several inputs, K_STEM_INDEX.jpg with K the input's
// place on the command line, so that two inputs with the same names (two flights' folders of
// frame_000000.png) do not overwrite each other's overlays.
void write_overlay(const DetectArgs& a, const Frame& f, const FrameResult& r) {
  const std::string stem = f.file.empty() ? fs::path(f.source).stem().string() : fs::path(f.file).stem().string();
  std::string prefix;
  if (a.inputs.size() > 1) {
    const auto k = std::find(a.inputs.begin(), a.inputs.end(), f.source) - a.inputs.begin();
    prefix = std::to_string(k + 1) + "_";
  }
  char name[32];
  std::snprintf(name, sizeof name, "_%06d.jpg", f.index);
  const std::string path = (fs::path(a.overlay_dir) / (prefix + stem + name)).string();
  bool written = false;
  try {
    written = cv::imwrite(path, draw_overlay(f.bgr, r));
  } catch (const cv::Exception&) { written = false; }
  if (!written) throw Error(path + ": cannot write the overlay");
}

// The overlay folder is made, and shown writable, before any row is written.
void prepare_overlay_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path probe = fs::path(dir) / ".horizon_write_test";
  if (ec || !std::ofstream(probe)) throw Error(dir + ": cannot write overlays into this folder");
  fs::remove(probe, ec);
}

// The columns after the contract's (and after the filter's, when there is one).
std::vector<std::string> tail_values(const Frame& f, const FrameResult* r, const std::string& error) {
  std::vector<std::string> v;
  const bool att = r && r->has_attitude;
  v.push_back(f.file);
  v.push_back(f.t_s >= 0 ? format_number(f.t_s, 6) : "");
  v.push_back(att ? format_number(r->attitude_paper.roll_deg, 3) : "");
  v.push_back(att ? format_number(r->attitude_paper.pitch_deg, 3) : "");
  v.push_back(r ? r->detection.reason : "");
  v.push_back(r && !r->detection.has_horizon ? reason_name(r->detection.reason_code) : "");
  v.push_back(error);
  v.push_back(f.warning);
  // The candidate under --min-confidence: its line, attitude and confidence.
  if (!r || !r->detection.candidate) {
    v.insert(v.end(), 7, "");
  } else {
    for (double x : {r->p1.x, r->p1.y, r->p2.x, r->p2.y}) v.push_back(format_number(x, 2));
    v.push_back(format_number(r->attitude.roll_deg, 3));
    v.push_back(format_number(r->attitude.pitch_deg, 3));
    v.push_back(format_number(r->detection.confidence, 3));
  }
  v.push_back(r ? format_number(r->dip_deg, 4) : "");  // the dip correction applied to the attitude
  // From the frame's capture (its decoding) to this row, written right after.
  const bool captured = f.captured != std::chrono::steady_clock::time_point{};
  v.push_back(
      captured
          ? format_number(
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - f.captured).count(), 3)
          : "");
  return v;
}

// The detector's 1σ of the row's attitude (FrameResult::has_sigma), or empty.
void push_detector_sigma(const FrameResult* r, std::vector<std::string>& v) {
  const bool known = r && r->has_attitude && r->has_sigma;
  v.push_back(known ? format_number(r->roll_sigma_deg, 4) : "");
  v.push_back(known ? format_number(r->pitch_sigma_deg, 4) : "");
}

std::vector<std::string> row_values(const Frame& f, const FrameResult* r, const std::string& error) {
  auto v = contract_values(f, r);
  push_detector_sigma(r, v);
  const auto tail = tail_values(f, r, error);
  v.insert(v.end(), tail.begin(), tail.end());
  return v;
}

// Without a temporal filter frames are independent: batches of frames are decoded and detected
// on every core (one Pipeline per worker), and written in frame order.
//
// Frames in flight: 8 per worker, fewer when decoded frames are large (a video source decodes as
// it reads), so that the batch holds at most ~32 MB of pixels. Image files are decoded by the
// workers and freed as soon as they are detected, so their batches hold no pixels and can be long
// (64 per worker), which makes the wait at the end of a batch and the in-order writing (one worker
// idle meanwhile) rare. The Frames are recycled batch after batch: a video decodes into the
// buffers of the previous batch (FrameSource::next), so a steady stream allocates no frame memory.
class ParallelBatches {
 public:
  ParallelBatches(const DetectArgs& a, int threads)
      : a_(a), threads_(threads), batch_(size_t(8 * threads)), frames_(size_t(64 * threads)) {
    for (int i = 0; i < threads; ++i) pipes_.push_back(std::make_unique<Pipeline>(make_pipeline_options(a.common)));
  }

  // Reads the next batch; returns its size (0 at the end). The first batches are small and
  // double, so that the first rows come out at once (a pipe waits for them) while later ones
  // amortise the workers' start.
  size_t fill(FrameSource& source) {
    constexpr size_t kBatchBytes = size_t(32) << 20;
    size_t count = 0;
    const size_t limit = std::min(all_lazy_ ? frames_.size() : batch_, ramp_);
    ramp_ = std::min(2 * ramp_, frames_.size());
    while (count < limit && source.next(frames_[count])) {
      const Frame& f = frames_[count++];
      if (!f.lazy) all_lazy_ = false;
      if (!f.bgr.empty()) {
        const size_t bytes = f.bgr.total() * f.bgr.elemSize();
        batch_ = std::clamp(kBatchBytes / std::max<size_t>(bytes, 1), size_t(threads_), size_t(8 * threads_));
      }
    }
    return count;
  }

  // Decodes and detects the batch on every worker.
  void detect(size_t count) {
    results_.clear();
    results_.resize(count);
    errors_.assign(count, "");
    std::atomic<size_t> next{0};
    auto worker = [&](int w) {
      for (size_t i; (i = next.fetch_add(1)) < count;) detect_one(i, *pipes_[size_t(w)]);
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < threads_; ++w) pool.emplace_back(worker, w);
    worker(0);
    for (auto& t : pool) t.join();
  }

  // Writes the batch in frame order; returns how many of its frames failed.
  int write(size_t count, RowWriter& writer, Progress& progress, int& n) const {
    int failed = 0;
    for (size_t i = 0; i < count; ++i) {
      if (!errors_[i].empty()) {
        ++failed;
        std::fprintf(stderr, "horizon detect: %s\n", errors_[i].c_str());
      }
      if (!frames_[i].warning.empty())
        std::fprintf(stderr, "horizon detect: warning: %s\n", frames_[i].warning.c_str());
      writer.write(row_values(frames_[i], results_[i].get(), errors_[i]));
      progress.update(++n);
    }
    return failed;
  }

 private:
  void detect_one(size_t i, Pipeline& pipe) {
    Frame& fr = frames_[i];
    fr.decode();
    errors_[i] = fr.error;
    if (!fr.error.empty()) return;
    try {
      results_[i] = std::make_unique<FrameResult>(pipe.process(fr.bgr, nullptr, fr.format_band));
      if (!a_.overlay_dir.empty()) write_overlay(a_, fr, *results_[i]);
    } catch (const std::exception& e) {  // horizon::Error, cv::Exception, std::bad_alloc: this frame only
      errors_[i] = fr.source + " frame " + std::to_string(fr.index) + ": " + e.what();
    }
    if (!fr.file.empty()) fr.bgr.release();  // a decoded image file is not recycled: free it now
  }

  const DetectArgs& a_;
  int threads_;
  size_t batch_;
  bool all_lazy_ = true;            // false from the first frame that arrives decoded (a video)
  size_t ramp_ = size_t(threads_);  // the next batch's cap while the batches grow
  std::vector<Frame> frames_;
  std::vector<std::unique_ptr<Pipeline>> pipes_;
  std::vector<std::unique_ptr<FrameResult>> results_;
  std::vector<std::string> errors_;
};

int run_parallel(const DetectArgs& a, FrameSource& source, RowWriter& writer, Progress& progress, int threads, int& n) {
  source.set_lazy_images(true);
  cv::setNumThreads(1);  // the parallelism is across frames; OpenCV's own pool would oversubscribe
  ParallelBatches batches(a, threads);
  int failed = 0;
  for (size_t count; !stop_requested() && (count = batches.fill(source)) > 0;) {
    batches.detect(count);
    failed += batches.write(count, writer, progress, n);
  }
  progress.finish();
  writer.flush();
  if (failed) std::fprintf(stderr, "horizon detect: %d of %d frames failed\n", failed, n);
  return failed ? 1 : 0;
}

// The track of one input sequence: a Tracker fed in frame order, with the gyro and altitude.
struct Sequence {
  TrackerParams params;
  ImuLog imu, telemetry;
  std::unique_ptr<Tracker> tracker;
  std::string source;

  bool altitude_from_log = false;  // the dip correction follows the log's altitude (no --altitude)
  bool warned_gyro_gap = false;
  size_t imu_fed = 0;  // samples of `imu` the tracker has (more arrive over MAVLink)
  const ImuLog& altitude() const { return !telemetry.altitude.empty() ? telemetry : imu; }
  void start_if_new(const std::string& frame_source) {  // one track per input sequence
    if (tracker && frame_source == source) return;
    tracker = std::make_unique<Tracker>(params);
    imu_fed = 0;
    feed_new_imu();
    source = frame_source;
  }
  void feed_new_imu() {
    if (!tracker || imu_fed >= imu.samples.size()) return;
    tracker->add_imu({imu.samples.begin() + long(imu_fed), imu.samples.end()});
    imu_fed = imu.samples.size();
  }
};

Sequence make_sequence(const DetectArgs& a) {
  if (!a.imu_file.empty() && a.filter != Filter::kKalman)
    throw Error("--imu: gyro fusion runs in the Kalman filter; add --filter kalman");
  Sequence q;
  q.params.filter = a.filter;
  q.params.kalman = a.kalman;
  q.params.validate();
  if (!a.imu_file.empty()) q.imu = read_imu_csv(a.imu_file);
  if (!a.telemetry_file.empty()) q.telemetry = read_telemetry_csv(a.telemetry_file);
  q.altitude_from_log = !a.common.altitude_m && !q.altitude().altitude.empty();
  return q;
}

// One frame of a sequence: detected with the tracker's prediction as the prior, then filtered.
// roll_deg, pitch_deg (contract columns 7, 8) become the filtered values, and the raw ones follow.
std::vector<std::string> track_frame(Pipeline& pipe, Sequence* seq, const Frame& f, std::unique_ptr<FrameResult>& r,
                                     std::string& error) {
  error = f.error;
  if (seq && error.empty() && f.t_s < 0)
    error = f.source + ": no timestamps for the filter (give --fps for folders and image lists)";
  if (error.empty()) {
    try {
      const std::optional<Attitude> pred = seq ? seq->tracker->predict(f.t_s) : std::nullopt;
      if (seq && seq->altitude_from_log) {  // the log's altitude, where it has one
        const double alt = seq->altitude().altitude_at(f.t_s);
        pipe.set_altitude_m(alt >= 0 ? std::optional<double>(alt) : std::nullopt);
      }
      r = std::make_unique<FrameResult>(pipe.process(f.bgr, pred ? &*pred : nullptr, f.format_band));
    } catch (const std::exception& e) {  // horizon::Error, cv::Exception, std::bad_alloc: this frame only
      error = f.source + " frame " + std::to_string(f.index) + ": " + e.what();
    }
  }
  if (!seq) return row_values(f, r.get(), error);
  auto v = contract_values(f, r.get());
  {
    const bool att = r && r->has_attitude;
    TrackerOutput to;
    if (r)
      to = seq->tracker->update(f.t_s, att ? std::optional<Attitude>(r->attitude) : std::nullopt,
                                seq->altitude().altitude_at(f.t_s));
    v[7] = to.has_attitude ? format_number(to.attitude.roll_deg, 3) : "";
    v[8] = to.has_attitude ? format_number(to.attitude.pitch_deg, 3) : "";
    v.push_back(att ? format_number(r->attitude.roll_deg, 3) : "");
    v.push_back(att ? format_number(r->attitude.pitch_deg, 3) : "");
    v.push_back(r ? (to.gated ? "1" : "0") : "");
    // gyro: 1 the gyro carried the frame, 0 the camera alone did (TrackerOutput::gyro_used).
    const bool imu = seq->tracker->has_gyro();
    v.push_back(r && imu ? (to.gyro_used ? "1" : "0") : "");
    v.push_back(to.has_attitude ? format_number(to.roll_sigma_deg, 4) : "");  // the filter's 1σ
    v.push_back(to.has_attitude ? format_number(to.pitch_sigma_deg, 4) : "");
    push_detector_sigma(r.get(), v);  // of roll_raw_deg, pitch_raw_deg
    if (r && imu && !to.gyro_live && !seq->warned_gyro_gap) {
      seq->warned_gyro_gap = true;
      std::fprintf(stderr,
                   "horizon detect: %s: no gyro sample within %.2f s of t = %.3f s; the camera alone carries such "
                   "frames (column gyro = 0)\n",
                   f.source.c_str(), seq->params.gyro.max_hold_s, f.t_s);
    }
  }
  const auto tail = tail_values(f, r.get(), error);
  v.insert(v.end(), tail.begin(), tail.end());
  return v;
}

// Frames in order on this thread (a filter needs them so), decoding overlapped by a reader thread;
// with --realtime, the reader keeps only the newest frame (LatestFrames).
// --mavlink: before a frame, what the link brought (with gyro fusion, until the gyro covers the
// frame); after its row, the row's attitude out.
void link_before_frame(MavlinkBridge& link, Sequence* seq, const Frame& f) {
  std::vector<ImuSample> fresh;
  if (!seq) {
    ImuLog ignored;  // without a filter nothing uses the gyro or the altitude
    return link.poll(ignored, fresh, 0);
  }
  const bool fusing = seq->params.filter == Filter::kKalman;
  if (fusing && f.t_s >= 0)
    link.wait_for_gyro(f.t_s, seq->imu, fresh);
  else
    link.poll(seq->imu, fresh, 0);
  if (fusing) seq->feed_new_imu();
}

void link_after_row(MavlinkBridge& link, const std::vector<std::string>& row) {
  if (row[7].empty() || row[8].empty()) return link.heartbeat_if_due();  // roll_deg, pitch_deg
  link.send_attitude(std::stod(row[7]), std::stod(row[8]));
}

template <typename Frames>
int run_frames(const DetectArgs& a, Frames& frames, RowWriter& writer, Progress& progress, Sequence* seq, int& n,
               MavlinkBridge* link, OverlayVideo* video) {
  Pipeline pipe(make_pipeline_options(a.common));
  Frame f;
  int failed = 0;
  while (!stop_requested() && frames.next(f)) {
    if (seq) seq->start_if_new(f.source);
    if (link) link_before_frame(*link, seq, f);
    std::unique_ptr<FrameResult> r;
    std::string error;
    const auto row = track_frame(pipe, seq, f, r, error);
    writer.write(row);
    if (link) link_after_row(*link, row);
    if (!error.empty()) {
      ++failed;
      std::fprintf(stderr, "horizon detect: %s\n", error.c_str());
    }
    if (!f.warning.empty()) std::fprintf(stderr, "horizon detect: warning: %s\n", f.warning.c_str());
    if (r && video)
      video->write(f, *r);
    else if (r && !a.overlay_dir.empty())
      write_overlay(a, f, *r);
    progress.update(++n);
  }
  progress.finish();
  writer.flush();
  if (failed) std::fprintf(stderr, "horizon detect: %d of %d frames failed\n", failed, n);
  return failed ? 1 : 0;
}

int run_sequential(const DetectArgs& a, FrameSource& source, RowWriter& writer, Progress& progress, Sequence* seq,
                   int& n, MavlinkBridge* link, OverlayVideo* video) {
  if (!a.realtime) {
    PrefetchedFrames frames(source);
    return run_frames(a, frames, writer, progress, seq, n, link, video);
  }
  LatestFrames frames(source);
  const int rc = run_frames(a, frames, writer, progress, seq, n, link, video);
  if (!a.common.quiet && frames.dropped() > 0)
    std::fprintf(stderr, "horizon detect: --realtime dropped %lld frames to keep up\n", (long long)frames.dropped());
  return rc;
}

// --threads: 0 = every core; more threads than cores only contend, so they are capped there.
int worker_threads(int asked, bool quiet) {
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
  if (asked <= 0) return cores;
  if (asked > cores && !quiet)
    std::fprintf(stderr, "horizon detect: --threads %d is more than the %d cores; using %d\n", asked, cores, cores);
  return std::min(asked, cores);
}

// A camera, stream or pipeline among the inputs: frames are taken in order as they come.
bool any_live_input(const std::vector<std::string>& inputs) {
  return std::any_of(inputs.begin(), inputs.end(), [](const std::string& in) {
    const InputKind k = FrameSource::classify(in);
    return k == InputKind::kCamera || k == InputKind::kStream || k == InputKind::kPipeline;
  });
}

int run_detect(const DetectArgs& a) {
  make_pipeline_options(a.common);  // options and camera file checked before any output
  std::unique_ptr<OverlayVideo> video;
  if (overlay_is_video(a.overlay_dir))
    video = std::make_unique<OverlayVideo>(a.overlay_dir, a.fps);
  else if (!a.overlay_dir.empty())
    prepare_overlay_dir(a.overlay_dir);
  const bool filtering = a.filter != Filter::kNone || !a.imu_file.empty();
  Sequence seq = make_sequence(a);
  std::vector<std::string> cols = contract_columns();
  if (filtering)
    cols.insert(cols.end(), {"roll_raw_deg", "pitch_raw_deg", "gated", "gyro", "roll_sigma_deg", "pitch_sigma_deg",
                             "roll_raw_sigma_deg", "pitch_raw_sigma_deg"});
  else
    cols.insert(cols.end(), {"roll_sigma_deg", "pitch_sigma_deg"});  // the detector's own
  cols.insert(cols.end(),
              {"file", "t_s", "roll_paper_deg", "pitch_paper_deg", "reason", "reason_code", "error", "warning",
               "candidate_x1", "candidate_y1", "candidate_x2", "candidate_y2", "candidate_roll_deg",
               "candidate_pitch_deg", "candidate_confidence", "dip_deg", "latency_ms"});
  RowWriter writer(a.out, cols);
  FrameSource source(a.inputs, a.fps);
  source.set_max_pixels(a.max_pixels);
  Progress progress(a.common.quiet, "detect");
  if (progress.enabled()) progress.set_total(FrameSource::count_frames(a.inputs));
  const int threads = worker_threads(a.threads, a.common.quiet);
  std::unique_ptr<MavlinkBridge> link;
  if (!a.mavlink.spec.empty()) {
    link = std::make_unique<MavlinkBridge>(a.mavlink);  // bound before the first frame
    if (!a.common.altitude_m) seq.altitude_from_log = true;
  }
  const bool parallel = !filtering && threads > 1 && !a.realtime && !link && !video && !any_live_input(a.inputs);
  // --timing: the frame loop's own duration, from the first frame read to the last row written
  // (the process's start-up, mostly loading OpenCV's codec libraries, is not in it).
  const auto t_start = std::chrono::steady_clock::now();
  int n = 0;
  stop_on_signals();
  int rc = parallel
               ? run_parallel(a, source, writer, progress, threads, n)
               : run_sequential(a, source, writer, progress, filtering ? &seq : nullptr, n, link.get(), video.get());
  if (stop_requested()) {
    std::fprintf(stderr, "horizon detect: stopped by signal %d after %d frames; every row written is whole\n",
                 stop_signal(), n);
    rc = 128 + stop_signal();
  }
  if (link && !a.common.quiet)
    std::fprintf(stderr, "horizon detect: --mavlink read %lld gyro samples and %lld altitudes\n",
                 (long long)link->gyro_samples(), (long long)link->altitudes());
  if (a.timing) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const int workers = parallel ? threads : 1;
    std::fprintf(stderr, "horizon detect: %d frames in %.3f s (%.1f frames/s, %d worker%s)\n", n, s,
                 s > 0 ? n / s : 0.0, workers, workers == 1 ? "" : "s");
  }
  return rc;
}
}  // namespace

Runner add_detect(CLI::App& app) {
  auto args = std::make_shared<DetectArgs>();
  CLI::App* c = app.add_subcommand("detect", "Detect the horizon and attitude in images, folders or videos");
  c->add_option("inputs", args->inputs,
                "Image files, folders (images in name order), videos, camera indices or /dev/video*, stream URLs "
                "(rtsp://, udp://, http://) or GStreamer pipelines ending in appsink")
      ->required();
  c->add_option("--out,-o", args->out, "Output: FILE.csv, FILE.jsonl or - for CSV on stdout")->capture_default_str();
  c->add_option("--overlay", args->overlay_dir,
                "Overlays: FILE.mp4|.avi|.mkv for one video (frame number, time, legend), or a folder for an image "
                "per frame");
  c->add_option("--fps", args->fps, "Frame rate for timestamps of folders (and to override a video's)")
      ->check(CLI::Range(0.0, 10000.0));
  c->add_option("--max-pixels", args->max_pixels, "Larger images and video frames are refused (error rows)")
      ->check(CLI::Range(int64_t(1), int64_t(1) << 40))
      ->capture_default_str();
  c->add_option("--threads", args->threads, "Worker threads without a filter (0 = every core)")->capture_default_str();
  c->add_flag("--timing", args->timing, "Print the frame loop's duration and frames per second on stderr");
  c->add_flag("--realtime", args->realtime,
              "Live input: always detect on the newest frame, dropping frames when the detector falls behind");
  add_enum_option(c, "--filter", args->filter, {Filter::kNone, Filter::kGaussian, Filter::kKalman}, filter_name,
                  "Temporal filter over the sequence");
  c->add_option("--imu", args->imu_file,
                "Gyro log t_s,gx_rad_s,gy_rad_s,gz_rad_s (body rates) to fuse (needs --filter kalman)");
  c->add_option("--telemetry", args->telemetry_file,
                "CSV with t_s and altitude_m: detections below 8 m are not trusted");
  add_kalman_options(c, args->kalman, "from horizon compare");
  c->add_option("--mavlink", args->mavlink.spec,
                "MAVLink v2 link: udp:HOST:PORT, udpin:HOST:PORT or serial:DEVICE:BAUD. Sends HEARTBEAT, ATTITUDE and "
                "ATTITUDE_QUATERNION; reads HIGHRES_IMU/SCALED_IMU (gyro, with --filter kalman) and "
                "GLOBAL_POSITION_INT/ALTITUDE (altitude, under a filter)");
  c->add_option("--mavlink-sysid", args->mavlink.sysid, "Our MAVLink system ID")->capture_default_str();
  c->add_option("--mavlink-compid", args->mavlink.compid, "Our MAVLink component ID (191: onboard computer)")
      ->capture_default_str();
  c->add_option("--mavlink-time-offset", args->mavlink.time_offset_s,
                "Seconds added to the autopilot's time stamps to put them on the frames' clock")
      ->capture_default_str();
  add_common_options(c, args->common);
  return [args] { return run_detect(*args); };
}

}  // namespace horizon::cli
