// Overlay glyphs out of a grey image. An OSD draws text, a crosshair and gauges as strokes a few
// pixels wide, light or dark (often light with a dark outline), over whatever lies beneath them.
// A glyph's stroke is brighter (or darker) than every region at least a window wide around it:
// an opening over the window leaves the regions, and its dilation over three windows gives the
// brightest of them near each pixel (for dark strokes, a closing and its erosion the darkest).
// Most of a scene's own thin structures lie between regions as bright or as dark (a gap between
// branches and the sky beside it), and they stay; those that stand out from everything near them
// (a hot road far off in a thermal frame) are taken too, which the caller allows for. The glyphs'
// pixels, grown by one pixel for their outlines and anti-aliasing, are then filled from the
// pixels around them.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace horizon {

struct MorphScratch {         // erode_u8 and dilate_u8's buffers, reused across calls
  cv::Mat padded;             // the horizontal pass, with the window's rows of border above and below
  std::vector<uint8_t> line;  // one row with its border
};

struct GlyphWorkspace {  // reused across calls: a steady image size allocates nothing
  MorphScratch pass;
  cv::Mat opened, closed, strokes, mask;
  std::vector<uint16_t> column_sum, column_count;  // fill_glyphs: one row's window down each column
};

// The window of the glyph filter for an image of `size`: `fraction` of its longer side, odd, at
// least 3 px.
int glyph_window_px(double fraction, cv::Size size);

// Finds the glyphs of `gray8` (CV_8UC1): ws.mask (CV_8UC1, 255 = a glyph's pixel, grown by one
// pixel) over the strokes that stand out by at least `min_contrast` grey levels. `window` is odd
// and at least 3. Returns the number of stroke pixels before growing.
int find_glyphs(const cv::Mat& gray8, int window, int min_contrast, GlyphWorkspace& ws);

// `out` receives `gray8` with each pixel of ws.mask (find_glyphs on an image of the same size)
// given the mean of the unmasked pixels within `window` of it, or kept where there are none.
// `out` must not be `gray8`.
void fill_glyphs(const cv::Mat& gray8, int window, GlyphWorkspace& ws, cv::Mat& out);

// The minimum (erode) or maximum (dilate) over the window × window square centred on each pixel
// of a CV_8UC1 image, the square cut at the image's edges: cv::erode and cv::dilate with a
// rectangular element and their default border, in O(log window) passes (spans doubled). dst
// may be src.
void erode_u8(const cv::Mat& src, int window, MorphScratch& scratch, cv::Mat& dst);
void dilate_u8(const cv::Mat& src, int window, MorphScratch& scratch, cv::Mat& dst);

}  // namespace horizon
