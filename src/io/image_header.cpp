#include "io/image_header.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>

namespace horizon {

namespace {

constexpr int64_t kMax = std::numeric_limits<int64_t>::max();

// a × b, saturated at kMax; both are non-negative.
int64_t mul_sat(int64_t a, int64_t b) {
  if (a == 0 || b == 0) return 0;
  return a > kMax / b ? kMax : a * b;
}

// Pixels of up to four channels for w × h pixels of `channels` channels; 0 for no positive size.
int64_t claim(int64_t w, int64_t h, int64_t channels = 1) {
  if (w <= 0 || h <= 0) return 0;
  return mul_sat(mul_sat(w, h), std::max<int64_t>(1, (channels + 3) / 4));
}

// Unsigned integers of n ≤ 8 bytes, big- and little-endian, and a signed little-endian 32-bit one.
uint64_t be(const unsigned char* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = v << 8 | p[i];
  return v;
}
uint64_t le(const unsigned char* p, int n) {
  uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = v << 8 | p[i];
  return v;
}
int64_t le_i32(const unsigned char* p) { return int64_t(int32_t(uint32_t(le(p, 4)))); }

// The larger of an image's claim and its tile's (TIFF, OpenEXR: a tile may exceed the image);
// 0 when the image names no size.
int64_t with_tile(int64_t image, int64_t tile_w, int64_t tile_h, int64_t channels) {
  return image == 0 ? 0 : std::max(image, claim(tile_w, tile_h, channels));
}

// Random reads from the file; a read past its end fails.
class Bytes {
 public:
  explicit Bytes(const std::string& path) : in_(path, std::ios::binary) {}
  bool opened() const { return in_.is_open(); }
  // Up to n bytes from the start; how many there were.
  size_t head(unsigned char* out, size_t n) {
    in_.read(reinterpret_cast<char*>(out), std::streamsize(n));
    return size_t(in_.gcount());
  }
  bool read(uint64_t offset, void* out, size_t n) {
    if (offset > uint64_t(std::numeric_limits<std::streamoff>::max())) return false;
    in_.clear();
    in_.seekg(std::streamoff(offset));
    return bool(in_.read(static_cast<char*>(out), std::streamsize(n)));
  }
  // An unsigned integer of n ≤ 8 bytes at offset, big- or little-endian; false past the end.
  bool uint(uint64_t offset, int n, bool big_endian, uint64_t& v) {
    unsigned char b[8];
    if (!read(offset, b, size_t(n))) return false;
    v = big_endian ? be(b, n) : le(b, n);
    return true;
  }

 private:
  std::ifstream in_;
};

bool starts_with(const unsigned char* head, size_t got, std::string_view sig, size_t at = 0) {
  return got >= at + sig.size() && std::memcmp(head + at, sig.data(), sig.size()) == 0;
}

// PNG: the IHDR chunk, first after the signature.
int64_t png_pixels(const unsigned char* h, size_t got) {
  if (!starts_with(h, got, "IHDR", 12) || got < 24) return 0;
  return claim(int64_t(be(h + 16, 4)), int64_t(be(h + 20, 4)));
}

// JPEG: the first start-of-frame segment (precision, height, width, components).
int64_t jpeg_pixels(Bytes& f) {
  uint64_t at = 2;
  for (int segments = 0; segments < 4096; ++segments) {
    unsigned char m[2];
    if (!f.read(at, m, 2) || m[0] != 0xFF) return 0;
    if (m[1] == 0xFF) {  // a fill byte before the marker
      ++at;
      continue;
    }
    const int type = m[1];
    if (type == 0x01 || (type >= 0xD0 && type <= 0xD7)) {  // markers without a length
      at += 2;
      continue;
    }
    uint64_t len = 0;
    if (!f.uint(at + 2, 2, true, len) || len < 2) return 0;
    if (type >= 0xC0 && type <= 0xCF && type != 0xC4 && type != 0xC8 && type != 0xCC) {
      unsigned char s[6];
      if (!f.read(at + 4, s, 6)) return 0;
      return claim(int64_t(be(s + 3, 2)), int64_t(be(s + 1, 2)), s[5]);
    }
    at += 2 + len;
  }
  return 0;
}

// BMP: the info header's width and height (16-bit in the OS/2 core header, signed 32-bit in the
// others, where a negative height means top-down rows).
int64_t bmp_pixels(const unsigned char* h, size_t got) {
  if (got < 26) return 0;
  if (le(h + 14, 4) == 12) return claim(int64_t(le(h + 18, 2)), int64_t(le(h + 20, 2)));
  const int64_t w = le_i32(h + 18), ht = le_i32(h + 22);
  return claim(w, ht < 0 ? -ht : ht);
}

// Decimal tokens of a text header from `at`, skipping blanks and '#' comments to the line's end
// (PNM); false at a character that is neither, or past the header's first 64 KiB.
bool next_number(Bytes& f, uint64_t& at, int64_t& v) {
  char c = 0;
  for (;;) {
    if (at >= 65536 || !f.read(at, &c, 1)) return false;
    if (c == '#') {
      while (at < 65536 && f.read(++at, &c, 1) && c != '\n' && c != '\r') {}
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++at;
    } else {
      break;
    }
  }
  v = 0;
  int digits = 0;
  while (f.read(at, &c, 1) && std::isdigit(static_cast<unsigned char>(c))) {
    if (++digits > 12) return false;
    v = v * 10 + (c - '0');
    ++at;
  }
  return digits > 0;
}

// PNM (P1–P6): width and height, the first two numbers after the magic.
int64_t pnm_pixels(Bytes& f) {
  uint64_t at = 2;
  int64_t w = 0, h = 0;
  if (!next_number(f, at, w) || !next_number(f, at, h)) return 0;
  return claim(w, h);
}

// TIFF and BigTIFF: the first image's width, length and samples per pixel, and its tile's size.
int64_t tiff_pixels(Bytes& f, bool big_endian, bool big_tiff) {
  const int off_n = big_tiff ? 8 : 4, count_n = big_tiff ? 8 : 2, entry_n = big_tiff ? 20 : 12;
  uint64_t ifd = 0, entries = 0;
  if (!f.uint(big_tiff ? 8 : 4, off_n, big_endian, ifd) || !f.uint(ifd, count_n, big_endian, entries)) return 0;
  int64_t w = 0, h = 0, spp = 1, tile_w = 0, tile_h = 0;
  for (uint64_t i = 0; i < std::min<uint64_t>(entries, 4096); ++i) {
    const uint64_t e = ifd + uint64_t(count_n) + i * uint64_t(entry_n);
    uint64_t tag = 0, type = 0, v = 0;
    if (!f.uint(e, 2, big_endian, tag) || !f.uint(e + 2, 2, big_endian, type)) return 0;
    const uint64_t value_at = e + 4 + uint64_t(big_tiff ? 8 : 4);
    const int size = type == 3 ? 2 : type == 4 ? 4 : type == 16 ? 8 : 0;  // SHORT, LONG, LONG8
    if (size == 0 || !f.uint(value_at, size, big_endian, v)) continue;
    const auto iv = int64_t(std::min<uint64_t>(v, uint64_t(kMax)));
    if (tag == 256) w = iv;
    if (tag == 257) h = iv;
    if (tag == 277) spp = iv;
    if (tag == 322) tile_w = iv;
    if (tag == 323) tile_h = iv;
  }
  return with_tile(claim(w, h, spp), tile_w, tile_h, spp);
}

// WebP: the canvas of the extended format, or the frame of a lossy or lossless one.
int64_t webp_pixels(const unsigned char* h, size_t got) {
  if (got < 30) return 0;
  if (starts_with(h, got, "VP8X", 12)) return claim(int64_t(le(h + 24, 3)) + 1, int64_t(le(h + 27, 3)) + 1);
  if (starts_with(h, got, "VP8L", 12) && h[20] == 0x2F) {
    const uint64_t b = le(h + 21, 4);
    return claim(int64_t(b & 0x3FFF) + 1, int64_t(b >> 14 & 0x3FFF) + 1);
  }
  if (starts_with(h, got, "VP8 ", 12) && starts_with(h, got, "\x9D\x01\x2A", 23))
    return claim(int64_t(le(h + 26, 2) & 0x3FFF), int64_t(le(h + 28, 2) & 0x3FFF));
  return 0;
}

// A JPEG 2000 codestream at `at`: its SIZ segment (image and offset sizes, components), which the
// decoder allocates each component from.
int64_t j2k_pixels(Bytes& f, uint64_t at) {
  unsigned char s[42];
  if (!f.read(at, s, 42) || s[0] != 0xFF || s[1] != 0x4F || s[2] != 0xFF || s[3] != 0x51) return 0;
  const auto x = int64_t(be(s + 8, 4)), y = int64_t(be(s + 12, 4));
  const auto x0 = int64_t(be(s + 16, 4)), y0 = int64_t(be(s + 20, 4));
  return claim(x - x0, y - y0, int64_t(be(s + 40, 2)));
}

// JP2: the top-level boxes up to the contiguous codestream box.
int64_t jp2_pixels(Bytes& f) {
  uint64_t at = 0;
  for (int boxes = 0; boxes < 1024; ++boxes) {
    uint64_t len = 0, header = 8;
    unsigned char type[4];
    if (!f.uint(at, 4, true, len) || !f.read(at + 4, type, 4)) return 0;
    if (len == 1) {  // the length follows as 64 bits
      if (!f.uint(at + 8, 8, true, len)) return 0;
      header = 16;
    }
    if (std::memcmp(type, "jp2c", 4) == 0) return j2k_pixels(f, at + header);
    if (len < header) return 0;  // 0 is "to the end of the file": no codestream box follows
    at += len;
  }
  return 0;
}

// OpenEXR: the first header's attributes (name, type, size, value), up to its closing null.
// dataWindow is the decoded size, tiles a tiled file's tile, channels the planes.
int64_t exr_pixels(Bytes& f) {
  uint64_t at = 8;
  int64_t w = 0, h = 0, tile_w = 0, tile_h = 0, channels = 0;
  auto text = [&](std::string& s) {  // a null-terminated name of at most 255 characters
    s.clear();
    char c = 0;
    while (s.size() < 256 && f.read(at++, &c, 1) && c != 0) s.push_back(c);
    return c == 0 && s.size() < 256;
  };
  for (int attributes = 0; attributes < 1024; ++attributes) {
    std::string name, type;
    if (!text(name)) return 0;
    if (name.empty()) break;
    uint64_t size = 0;
    if (!text(type) || !f.uint(at, 4, false, size)) return 0;
    at += 4;
    unsigned char v[16];
    if (name == "dataWindow" && type == "box2i" && size == 16 && f.read(at, v, 16)) {
      w = le_i32(v + 8) - le_i32(v) + 1;  // xMax − xMin + 1
      h = le_i32(v + 12) - le_i32(v + 4) + 1;
    }
    if (name == "tiles" && type == "tiledesc" && size >= 8 && f.read(at, v, 8)) {
      tile_w = int64_t(le(v, 4));
      tile_h = int64_t(le(v + 4, 4));
    }
    if (name == "channels" && type == "chlist") channels = int64_t(size / 18);  // ≥ 18 bytes each
    at += size;
  }
  return with_tile(claim(w, h, channels), tile_w, tile_h, channels);
}

// Radiance HDR: the resolution line after the blank line that ends the header ("-Y 480 +X 640").
int64_t hdr_pixels(Bytes& f) {
  char c = 0, previous = 0;
  uint64_t at = 0;
  while (!(previous == '\n' && c == '\n')) {
    previous = c;
    if (at >= 65536 || !f.read(at++, &c, 1)) return 0;
  }
  std::string line;
  while (line.size() < 128 && f.read(at++, &c, 1) && c != '\n') line.push_back(c);
  long long n[2] = {0, 0};
  char axis[2][3] = {};
  if (std::sscanf(line.c_str(), "%2s %lld %2s %lld", axis[0], &n[0], axis[1], &n[1]) != 4) return 0;
  return claim(n[0], n[1]);
}

}  // namespace

ImageHeader read_image_header(const std::string& path) {
  Bytes f(path);
  if (!f.opened()) return {};
  std::array<unsigned char, 32> head{};
  const size_t got = f.head(head.data(), head.size());
  const unsigned char* h = head.data();
  if (starts_with(h, got, "\x89PNG\r\n\x1A\n")) return {true, "PNG", png_pixels(h, got)};
  if (starts_with(h, got, "\xFF\xD8\xFF")) return {true, "JPEG", jpeg_pixels(f)};
  if (starts_with(h, got, "BM")) return {true, "BMP", bmp_pixels(h, got)};
  if (got >= 3 && h[0] == 'P' && h[1] >= '1' && h[1] <= '6' && std::isspace(h[2])) return {true, "PNM", pnm_pixels(f)};
  if (starts_with(h, got, std::string_view("II*\0", 4))) return {true, "TIFF", tiff_pixels(f, false, false)};
  if (starts_with(h, got, std::string_view("MM\0*", 4))) return {true, "TIFF", tiff_pixels(f, true, false)};
  if (starts_with(h, got, std::string_view("II+\0", 4))) return {true, "TIFF", tiff_pixels(f, false, true)};
  if (starts_with(h, got, std::string_view("MM\0+", 4))) return {true, "TIFF", tiff_pixels(f, true, true)};
  if (starts_with(h, got, "RIFF") && starts_with(h, got, "WEBP", 8)) return {true, "WebP", webp_pixels(h, got)};
  if (starts_with(h, got, std::string_view("\0\0\0\x0CjP  \r\n\x87\n", 12))) return {true, "JPEG 2000", jp2_pixels(f)};
  if (starts_with(h, got, "\xFF\x4F\xFF\x51")) return {true, "JPEG 2000", j2k_pixels(f, 0)};
  if (starts_with(h, got, "\x76\x2F\x31\x01")) return {true, "OpenEXR", exr_pixels(f)};
  if (starts_with(h, got, "#?RADIANCE") || starts_with(h, got, "#?RGBE")) return {true, "Radiance HDR", hdr_pixels(f)};
  return {true, nullptr, 0};  // opened, in no format of kImageFormatNames
}

}  // namespace horizon
