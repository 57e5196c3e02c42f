#include "horizon/frame_source.hpp"
#include "horizon/error.hpp"
#include "horizon/image.hpp"
#include "io/image_header.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cctype>
#include <climits>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <thread>

namespace fs = std::filesystem;

namespace horizon {

namespace {
std::string lower_ext(const std::string& p) {
  std::string e = fs::path(p).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}
}  // namespace

bool FrameSource::is_video_path(const std::string& p) {
  static const std::vector<std::string> v{".mp4", ".avi", ".mkv",  ".mov", ".webm",
                                          ".m4v", ".mpg", ".mpeg", ".wmv", ".ts"};
  return std::find(v.begin(), v.end(), lower_ext(p)) != v.end();
}
bool FrameSource::is_image_path(const std::string& p) {
  static const std::vector<std::string> v{".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp",
                                          ".pgm", ".ppm",  ".pnm", ".jp2", ".exr", ".hdr"};
  return std::find(v.begin(), v.end(), lower_ext(p)) != v.end();
}

const char* input_kind_name(InputKind k) {
  switch (k) {
    case InputKind::kFolder: return "folder";
    case InputKind::kImage: return "image";
    case InputKind::kVideoFile: return "video";
    case InputKind::kCamera: return "camera";
    case InputKind::kStream: return "stream";
    case InputKind::kPipeline: return "pipeline";
    case InputKind::kMissing: return "missing";
  }
  return "unknown";
}

namespace {
bool all_digits(const std::string& s) {
  return !s.empty() && s.size() <= 4 &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}
}  // namespace

InputKind FrameSource::classify(const std::string& in) {
  std::error_code ec;
  if (fs::is_directory(in, ec)) return InputKind::kFolder;
  if (fs::exists(in, ec)) {
    if (fs::is_character_file(in, ec)) return InputKind::kCamera;  // /dev/video0
    if (is_image_path(in)) return InputKind::kImage;
    if (!is_video_path(in) && fs::is_regular_file(in, ec) && cv::haveImageReader(in)) return InputKind::kImage;
    return InputKind::kVideoFile;
  }
  if (all_digits(in)) return InputKind::kCamera;
  if (in.find("://") != std::string::npos) return InputKind::kStream;
  if (in.find('!') != std::string::npos) return InputKind::kPipeline;
  return InputKind::kMissing;
}

int64_t FrameSource::count_frames(const std::vector<std::string>& inputs) {
  int64_t n = 0;
  for (const auto& in : inputs) {
    switch (classify(in)) {
      case InputKind::kFolder: n += int64_t(list_images(in).size()); break;
      case InputKind::kImage:
      case InputKind::kMissing: n += 1; break;  // one frame, or one error row
      case InputKind::kVideoFile: {
        cv::VideoCapture v;
        const double count = v.open(in, cv::CAP_FFMPEG) ? v.get(cv::CAP_PROP_FRAME_COUNT) : 0.0;
        if (!(count > 0)) return -1;
        n += int64_t(count);
        break;
      }
      default: return -1;
    }
  }
  return n;
}

std::vector<std::string> FrameSource::list_images(const std::string& folder) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.is_regular_file() && is_image_path(e.path().string())) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

namespace {
std::string too_large(const std::string& path, int64_t pixels, int64_t max_pixels) {
  return path + ": " + std::to_string(pixels) + " pixels is more than --max-pixels " + std::to_string(max_pixels) +
         "; not decoded";
}
}  // namespace

struct FrameSource::Impl {
  std::vector<std::string> inputs;
  double fps = 0;
  size_t input = 0;  // current input
  bool opened = false;
  std::vector<std::string> files;  // images of the current input
  size_t file_i = 0;
  cv::VideoCapture video;
  bool is_video = false;
  bool live = false;
  std::chrono::steady_clock::time_point first_capture{};
  int index = 0;
  std::string open_error;
  bool lazy = false;
  bool next(Frame& f);
  // A video file's length from its container (0 when it does not say), and the failed reads
  // since the last frame (skip_damaged_frame).
  static constexpr int kStuckReads = 32, kCountSlack = 2;
  int64_t max_pixels = kDefaultMaxImagePixels;
  int frame_count = 0;
  int failed_reads = 0;

  void open(const std::string& src);
  void open_video(const std::string& src, InputKind kind);
  void next_input();
  bool read_video_frame(const std::string& src, cv::Mat reuse, Frame& f);
  bool read_decodable(cv::Mat& img);
  bool skip_damaged_frame(const std::string& src, Frame& f);
};

// The current input by its kind (FrameSource::classify); open_error says why it cannot be read.
void FrameSource::Impl::open(const std::string& src) {
  opened = true;
  files.clear();
  file_i = 0;
  index = 0;
  is_video = live = false;
  open_error.clear();
  const InputKind kind = FrameSource::classify(src);
  switch (kind) {
    case InputKind::kFolder:
      files = list_images(src);
      if (files.empty()) open_error = src + ": folder holds no images";
      break;
    case InputKind::kImage:
      if (std::error_code ec; !fs::is_regular_file(src, ec))  // a FIFO would block the batch
        open_error = src + ": not a regular file (a FIFO or a device that is not a camera), so not read as an image";
      else
        files = {src};
      break;
    case InputKind::kMissing:
      open_error = src + ": no such file or folder (nor a camera index, a URL or a GStreamer pipeline)";
      break;
    default: open_video(src, kind);
  }
}

// A video file, camera, stream or pipeline through the backend its form asks for.
void FrameSource::Impl::open_video(const std::string& src, InputKind kind) {
  is_video = true;
  live = kind != InputKind::kVideoFile;
  bool ok = false;
  try {
    switch (kind) {
      case InputKind::kCamera:
        ok = all_digits(src) ? video.open(std::stoi(src), cv::CAP_V4L2) || video.open(std::stoi(src))
                             : video.open(src, cv::CAP_V4L2);
        break;
      case InputKind::kPipeline: ok = video.open(src, cv::CAP_GSTREAMER); break;
      case InputKind::kStream: ok = video.open(src, cv::CAP_FFMPEG); break;
      default:  // a FIFO is opened once: each open waits for a writer
        ok = video.open(src, cv::CAP_FFMPEG) || (fs::is_regular_file(src) && video.open(src));
    }
  } catch (const cv::Exception& e) { ok = false; }
  if (ok && video.isOpened()) {
    const double n = live ? 0.0 : video.get(cv::CAP_PROP_FRAME_COUNT);
    frame_count = n > 0 && n < 1e9 ? int(n) : 0;
    failed_reads = 0;
    return;
  }
  static const char* what[] = {"",
                               "",
                               "the video (not an image, and OpenCV cannot open it as a video)",
                               "the camera (V4L2)",
                               "the stream (FFmpeg)",
                               "the GStreamer pipeline (it must end in appsink)",
                               ""};
  open_error = src + ": cannot open " + what[int(kind)];
}

void FrameSource::Impl::next_input() {
  open_error.clear();
  files.clear();
  is_video = false;
  file_i = 0;
  ++input;
  opened = false;
}

// The next frame the decoder gives.
bool FrameSource::Impl::read_decodable(cv::Mat& img) {
  bool ok = false;
  try {
    ok = video.read(img);
  } catch (const cv::Exception&) { ok = false; }
  if (ok && !img.empty()) {
    failed_reads = 0;
    return true;
  }
  return false;
}

// A video file whose container promises more frames than have been given: the decoder could not
// give this one (a damaged packet, or a file cut short). It becomes an error row and reading goes
// on, so one bad packet costs its own frames and not the rest of the video. FFmpeg drops the
// damaged packets as it reads on; a decoder that stays stuck is moved past the damage by a seek
// to the next frame's number. The rows stop at the container's count (less kCountSlack).
bool FrameSource::Impl::skip_damaged_frame(const std::string& src, Frame& f) {
  // A container without an index estimates its count from the duration and the frame rate, a
  // frame or two over: a stream that ends within kCountSlack of its count has ended.
  if (live || frame_count == 0 || index >= frame_count - kCountSlack) return false;
  f.index = index++;
  f.error = src + ": frame " + std::to_string(f.index) + " of " + std::to_string(frame_count) +
            " cannot be decoded (the file is damaged or cut short)";
  if (++failed_reads >= kStuckReads) {
    failed_reads = 0;
    try {
      video.set(cv::CAP_PROP_POS_FRAMES, double(index));
    } catch (const cv::Exception&) {}
  }
  return true;
}

// The next frame of the open video into `f` (decoded into `reuse` when it has a buffer); false
// at its end, with the video released. A live input that ends before its first frame gives one
// frame that says so (OpenCV cannot tell a stream's end from a stall that outlasts its timeout,
// so a live input that ends later ends as a file does).
bool FrameSource::Impl::read_video_frame(const std::string& src, cv::Mat reuse, Frame& f) {
  cv::Mat img = std::move(reuse);
  const bool ok = read_decodable(img);
  f.captured = std::chrono::steady_clock::now();
  f.live = live;
  if (!ok) {
    if (skip_damaged_frame(src, f)) return true;
    const bool report = live && index == 0;
    video.release();
    if (!report) return false;
    f.index = 0;
    f.error = src + ": no frame arrived from the live input";
    index = -1;
    return true;
  }
  if (index == 0) first_capture = f.captured;
  f.index = index++;
  const double ms = video.get(cv::CAP_PROP_POS_MSEC);
  if (fps > 0)
    f.t_s = f.index / fps;
  else if (live)
    f.t_s = std::chrono::duration<double>(f.captured - first_capture).count();
  else
    f.t_s = ms >= 0 ? ms / 1000.0 : -1;
  if (int64_t(img.total()) > max_pixels) {
    f.error = too_large(src + " frame " + std::to_string(f.index), int64_t(img.total()), max_pixels);
    return true;
  }
  f.format_band = band_of_image(img);
  try {
    f.bgr = to_bgr8(img, src);
  } catch (const Error& e) { f.error = e.what(); }
  return true;
}

void FrameSource::set_lazy_images(bool lazy) { impl_->lazy = lazy; }
void FrameSource::set_max_pixels(int64_t max_pixels) { impl_->max_pixels = max_pixels; }

namespace {
// A JPEG (by its SOI marker) that does not end in an EOI marker was cut short: libjpeg fills the
// missing rows and only prints "Premature end of JPEG file".
bool truncated_jpeg(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char soi[2] = {0, 0};
  if (!in.read(soi, 2) || uint8_t(soi[0]) != 0xFF || uint8_t(soi[1]) != 0xD8) return false;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 64);  // writers may pad after the EOI
  std::string end(size_t(tail), '\0');
  in.seekg(size - tail);
  if (!in.read(end.data(), tail)) return false;
  return end.find("\xFF\xD9") == std::string::npos;
}
}  // namespace

void Frame::decode() {
  if (!lazy) return;
  lazy = false;
  try {
    bgr = read_image_bgr8(file, max_pixels, &format_band);
    if (truncated_jpeg(file)) warning = file + ": the JPEG is cut short; its missing rows were filled in";
  } catch (const Error& e) {
    error = e.what();
  } catch (const std::exception& e) {  // cv::Exception, std::bad_alloc: this frame is lost, not the batch
    error = file + ": cannot decode (" + e.what() + ")";
  }
  captured = std::chrono::steady_clock::now();
}

FrameSource::FrameSource(std::vector<std::string> inputs, double fps) : impl_(std::make_unique<Impl>()) {
  impl_->inputs = std::move(inputs);
  impl_->fps = fps;
}
FrameSource::~FrameSource() = default;

// Anything a backend throws while opening or reading an input ends that input with an error
// frame that names it, and the inputs after it are read as usual.
bool FrameSource::next(Frame& f) {
  try {
    return impl_->next(f);
  } catch (const std::exception& e) {
    Impl& m = *impl_;
    f = Frame{};
    f.source = m.input < m.inputs.size() ? m.inputs[m.input] : std::string();
    f.index = m.index;
    f.error = f.source + ": cannot be read (" + e.what() + ")";
    if (m.video.isOpened()) m.video.release();
    m.next_input();
    return true;
  }
}

bool FrameSource::Impl::next(Frame& f) {
  Impl& m = *this;
  while (m.input < m.inputs.size()) {
    const std::string& src = m.inputs[m.input];
    if (!m.opened) m.open(src);
    // A video frame is read into the buffer of the Frame passed in when nobody else holds it, so
    // a caller that recycles its Frames decodes without allocating a fresh buffer per frame.
    cv::Mat reuse;
    if (f.bgr.u && f.bgr.u->refcount == 1) reuse = std::move(f.bgr);
    f = Frame{};
    f.source = src;
    if (!m.open_error.empty()) {  // one frame that says why the input cannot be read
      f.index = 0;
      f.error = m.open_error;
      m.next_input();
      return true;
    }
    if (m.is_video) {
      if (m.read_video_frame(src, std::move(reuse), f)) return true;
    } else if (m.file_i < m.files.size()) {
      f.file = m.files[m.file_i++];
      f.index = m.index++;
      if (m.fps > 0) f.t_s = f.index / m.fps;
      f.lazy = true;
      f.max_pixels = m.max_pixels;
      if (!m.lazy) f.decode();
      return true;
    }
    m.next_input();
  }
  return false;
}

struct PrefetchedFrames::Impl {
  FrameSource& source;
  size_t depth;
  std::mutex m;
  std::condition_variable cv;
  std::deque<Frame> queue;
  bool done = false, stop = false;
  std::thread reader;

  Impl(FrameSource& s, int d) : source(s), depth(size_t(std::max(1, d))) {
    reader = std::thread([this] {
      Frame f;
      while (true) {
        {
          std::unique_lock<std::mutex> lock(m);
          cv.wait(lock, [this] { return stop || queue.size() < depth; });
          if (stop) break;
        }
        const bool more = source.next(f);  // decoding happens here, off the caller's thread
        std::lock_guard<std::mutex> lock(m);
        if (!more) {
          done = true;
          cv.notify_all();
          break;
        }
        queue.push_back(std::move(f));
        cv.notify_all();
      }
    });
  }
  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(m);
      stop = true;
    }
    cv.notify_all();
    if (reader.joinable()) reader.join();
  }
};

PrefetchedFrames::PrefetchedFrames(FrameSource& source, int depth) : impl_(std::make_unique<Impl>(source, depth)) {}
PrefetchedFrames::~PrefetchedFrames() = default;

bool PrefetchedFrames::next(Frame& f) {
  std::unique_lock<std::mutex> lock(impl_->m);
  impl_->cv.wait(lock, [this] { return !impl_->queue.empty() || impl_->done; });
  if (impl_->queue.empty()) return false;
  f = std::move(impl_->queue.front());
  impl_->queue.pop_front();
  impl_->cv.notify_all();
  return true;
}

struct LatestFrames::Impl {
  FrameSource& source;
  std::mutex m;
  std::condition_variable cv;
  Frame newest;
  bool fresh = false, done = false, stop = false;
  int64_t dropped = 0;
  std::thread reader;

  explicit Impl(FrameSource& s) : source(s) {
    reader = std::thread([this] {
      Frame f;
      while (true) {
        {
          std::lock_guard<std::mutex> lock(m);
          if (stop) break;
        }
        const bool more = source.next(f);  // blocks until the live input delivers
        std::lock_guard<std::mutex> lock(m);
        if (!more) {
          done = true;
          cv.notify_all();
          break;
        }
        if (fresh) ++dropped;  // the caller never took the previous one
        std::swap(newest, f);
        fresh = true;
        cv.notify_all();
      }
    });
  }
  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(m);
      stop = true;
    }
    if (reader.joinable()) reader.join();
  }
};

LatestFrames::LatestFrames(FrameSource& source) : impl_(std::make_unique<Impl>(source)) {}
LatestFrames::~LatestFrames() = default;

bool LatestFrames::next(Frame& f) {
  std::unique_lock<std::mutex> lock(impl_->m);
  impl_->cv.wait(lock, [this] { return impl_->fresh || impl_->done; });
  if (!impl_->fresh) return false;
  std::swap(f, impl_->newest);
  impl_->fresh = false;
  return true;
}

int64_t LatestFrames::dropped() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->dropped;
}

void check_image_file(const std::string& path, int64_t max_pixels) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path + ": no such file");
  if (fs::is_directory(path, ec)) throw Error(path + ": is a folder, not an image");
  const ImageHeader h = read_image_header(path);
  if (!h.opened) throw Error(path + ": cannot be opened for reading");
  if (!h.format)
    throw Error(path + ": cannot decode (not an image in a format Horizon reads: " + kImageFormatNames + ")");
  if (h.pixels == 0) throw Error(path + ": cannot decode (" + h.format + " header truncated or without a size)");
  if (h.pixels > max_pixels) throw Error(too_large(path, h.pixels, max_pixels));
}

cv::Mat read_image_bgr8(const std::string& path, int64_t max_pixels, SpectralBand* format_band) {
  check_image_file(path, max_pixels);
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_UNCHANGED | cv::IMREAD_IGNORE_ORIENTATION);
  } catch (const cv::Exception& e) { throw Error(path + ": cannot decode (" + e.msg + ")"); }
  if (img.empty()) throw Error(path + ": cannot decode (truncated or corrupt)");
  if (int64_t(img.total()) > max_pixels) throw Error(too_large(path, int64_t(img.total()), max_pixels));
  if (format_band) *format_band = band_of_image(img);
  return to_bgr8(img, path);
}

}  // namespace horizon
