// Frame sources at the library's edge: image files, folders (their images in name order) and
// videos (what OpenCV's FFmpeg backend opens), each frame decoded to 8-bit BGR.
//
// Thread safety: a FrameSource is read by one thread; PrefetchedFrames reads it on its own.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace horizon {

// Read an image file (any depth and channel count) and normalise it with to_bgr8 (image.hpp).
// Throws horizon::Error with the path and the reason (missing, unreadable, not an image).
cv::Mat read_image_bgr8(const std::string& path);

struct Frame {
  std::string source;  // the input path as given
  int index = 0;       // 0-based index within the source
  std::string file;    // the image file (for folders and single images), empty for videos
  double t_s = -1;     // timestamp in seconds (video time, or index / fps); < 0 when unknown
  cv::Mat bgr;         // 8-bit BGR, empty when `error` is set
  std::string error;   // why this frame could not be read
  bool lazy = false;   // an image file left for the caller to decode (see FrameSource::set_lazy_images)
  // Decode a lazy frame (sets bgr or error).
  void decode();
};

// Image files, folders (their images in name order) and videos (what OpenCV's FFmpeg backend
// opens), visited in the order given. A frame that cannot be decoded comes back with `error`
// set and the source goes on; an input that cannot be opened at all gives one such frame.
class FrameSource {
 public:
  explicit FrameSource(std::vector<std::string> inputs, double fps = 0);
  ~FrameSource();
  bool next(Frame& frame);
  // Image files are then not decoded by next(): `frame.file` is set and `frame.bgr` left empty
  // (`frame.lazy` true), so that workers can decode them in parallel. Videos are always decoded.
  void set_lazy_images(bool lazy);
  static bool is_video_path(const std::string& path);
  static bool is_image_path(const std::string& path);
  // The image files of a folder in name order.
  static std::vector<std::string> list_images(const std::string& folder);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads (and decodes) frames of a FrameSource on a background thread, `depth` frames ahead, so
// that decoding overlaps the caller's detection. Frames come out in the source's order.
class PrefetchedFrames {
 public:
  PrefetchedFrames(FrameSource& source, int depth = 2);
  ~PrefetchedFrames();
  bool next(Frame& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace horizon
