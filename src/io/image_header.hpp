// The format and size an image file's header claims, read from its first bytes without decoding.
// The frame readers call it before any decoder: a decoder allocates what the header claims, and
// a third-party decoder of a format Horizon does not read (DICOM, GDAL rasters) is never reached.
#pragma once

#include <cstdint>
#include <string>

namespace horizon {

// The formats Horizon decodes, as error messages name them.
inline constexpr const char* kImageFormatNames = "PNG, JPEG, BMP, TIFF, WebP, PNM, JPEG 2000, OpenEXR, Radiance HDR";

struct ImageHeader {
  bool opened = false;  // the file could be opened for reading
  // The format the first bytes name; nullptr when they name none of kImageFormatNames.
  const char* format = nullptr;
  // The largest buffer the decoder allocates from the header, in pixels of up to four channels:
  // width × height (or a TIFF's or EXR's tile, where larger) × ⌈channels / 4⌉. 0 when the format
  // is known but its header is truncated or names no positive size.
  int64_t pixels = 0;
};

// Reads the header of the file at `path`; a file that cannot be opened has opened = false.
ImageHeader read_image_header(const std::string& path);

}  // namespace horizon
