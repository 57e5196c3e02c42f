// Frame sources at the library's edge: image files, folders (their images in name order),
// videos, cameras and streams, each frame decoded to 8-bit BGR.
//
// Thread safety: a FrameSource is read by one thread; PrefetchedFrames and LatestFrames read it
// on their own.
#pragma once

#include "horizon/types.hpp"

#include <opencv2/core.hpp>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace horizon {

// The largest image, in pixels, that is decoded by default: 100 Mpx (a 12000 × 8000 still). A
// larger one would take gigabytes before the detector, which works at a few hundred pixels.
inline constexpr int64_t kDefaultMaxImagePixels = 100'000'000;

// Checks, before any decoder runs, that `path` is an image in a format Horizon reads (PNG, JPEG,
// BMP, TIFF, WebP, PNM, JPEG 2000, OpenEXR, Radiance HDR; by its first bytes, whatever its
// extension) whose header claims at most max_pixels. Throws horizon::Error with the path and the
// reason: missing, unreadable, another format, a header without a size, or too large.
void check_image_file(const std::string& path, int64_t max_pixels = kDefaultMaxImagePixels);

// Read an image file (any depth and channel count) and normalise it with to_bgr8 (image.hpp).
// Throws horizon::Error with the path and the reason: those of check_image_file, or a file that
// does not decode.
// `format_band`, when given, receives what the file's own format tells (band_of_image).
cv::Mat read_image_bgr8(const std::string& path, int64_t max_pixels = kDefaultMaxImagePixels,
                        SpectralBand* format_band = nullptr);

// What an input is, decided when it is opened (FrameSource::classify).
enum class InputKind : uint8_t {
  kFolder,     // a folder: its images in name order
  kImage,      // an image file (by its extension or its first bytes)
  kVideoFile,  // any other file OpenCV opens as a video (FFmpeg first), whatever its extension
  kCamera,     // a camera index ("0") or a V4L2 device (/dev/video0): live
  kStream,     // a URL (rtsp://, udp://, http://, tcp://, ...) through FFmpeg: live
  kPipeline,   // a GStreamer pipeline ending in appsink ("videotestsrc ! videoconvert ! appsink"): live
  kMissing,    // none of these: no such file, folder, camera or URL
};
const char* input_kind_name(InputKind kind);  // "folder", "image", "video", "camera", "stream", ...

struct Frame {
  std::string source;  // the input path as given
  int index = 0;       // 0-based index within the source
  std::string file;    // the image file (for folders and single images), empty for videos
  double t_s = -1;     // timestamp in seconds (video time, or index / fps); < 0 when unknown
  cv::Mat bgr;         // 8-bit BGR, empty when `error` is set
  // What the decoded image's own format told of its band, before it became `bgr` (band_of_image:
  // kThermal for single-channel 16-bit); pass it to Pipeline::process.
  SpectralBand format_band = SpectralBand::kUnknown;
  std::string error;  // why this frame could not be read
  // Decoded, with a doubt the decoder only printed: a JPEG cut short, its missing rows filled in.
  std::string warning;
  int64_t max_pixels = kDefaultMaxImagePixels;  // a lazy image larger than this is an error
  bool lazy = false;  // an image file left for the caller to decode (see FrameSource::set_lazy_images)
  bool live = false;  // from a camera, a stream or a pipeline: frames come in real time
  // When the frame was read (decoded) from its source, on the steady clock: a row's latency counts
  // from this time.
  std::chrono::steady_clock::time_point captured{};
  // Decode a lazy frame (sets bgr or error).
  void decode();
};

// Inputs visited in the order given: image files, folders (their images in name order), videos
// (any file OpenCV opens as one), cameras, stream URLs and GStreamer pipelines (InputKind). A
// frame that cannot be decoded comes back with `error` set and the source goes on; an input that
// cannot be opened at all gives one such frame, and so does a live input that stops delivering.
// A live input's t_s is the time since its first frame, on the steady clock.
class FrameSource {
 public:
  explicit FrameSource(std::vector<std::string> inputs, double fps = 0);
  ~FrameSource();
  bool next(Frame& frame);
  // Image files are then not decoded by next(): `frame.file` is set and `frame.bgr` left empty
  // (`frame.lazy` true), so that workers can decode them in parallel. Videos are always decoded.
  void set_lazy_images(bool lazy);
  // Frames larger than this (pixels) are error frames that say so (read_image_bgr8).
  void set_max_pixels(int64_t max_pixels);
  static bool is_video_path(const std::string& path);  // by the extension alone
  static bool is_image_path(const std::string& path);  // by the extension alone
  // What `input` is: a folder, an image, a camera, a URL or a pipeline by its form, and any other
  // existing file a video (opening it then says whether OpenCV can read it).
  static InputKind classify(const std::string& input);
  // How many frames the inputs hold (each video asked for its frame count), for a progress bar;
  // −1 when one of them cannot say (a live input, a video without a count).
  static int64_t count_frames(const std::vector<std::string>& inputs);
  // The image files of a folder in name order.
  static std::vector<std::string> list_images(const std::string& folder);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads (and decodes) frames of a FrameSource on a background thread, `depth` frames ahead, so
// that decoding overlaps the caller's detection. Frames come out in the source's order.
// (LatestFrames, below, is the live counterpart.)
class PrefetchedFrames {
 public:
  PrefetchedFrames(FrameSource& source, int depth = 2);
  ~PrefetchedFrames();
  bool next(Frame& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// For a live source (--realtime): a background thread reads every frame as it comes and keeps
// only the newest, so that the caller always gets the latest frame and a detector that falls
// behind drops frames instead of lagging. next() blocks until a frame newer than the last one
// returned arrives; the frames dropped meanwhile are counted (their indices are skipped).
class LatestFrames {
 public:
  explicit LatestFrames(FrameSource& source);
  ~LatestFrames();
  bool next(Frame& frame);
  int64_t dropped() const;  // frames read but never returned

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace horizon
