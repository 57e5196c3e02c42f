// The glyph filter (src/image/glyphs): its square minimum and maximum against OpenCV's; on
// rendered frames with an OSD drawn over them, the glyphs found and filled while the scene's own
// pixels stay; and the detector on thin skies under an OSD, with and without it.
#include "horizon/eval.hpp"
#include "horizon/ghld.hpp"
#include "horizon/sim.hpp"
#include "image/glyphs.hpp"
#include "image/processing.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>

using namespace horizon;

TEST(Glyphs, ErodeAndDilateAreOpenCvs) {
  cv::RNG rng(7);
  for (const cv::Size s : {cv::Size(1, 1), cv::Size(2, 7), cv::Size(9, 3), cv::Size(160, 100)})
    for (int w : {1, 3, 5, 9, 27}) {
      cv::Mat im(s, CV_8UC1), ours, theirs;
      MorphScratch tmp;
      rng.fill(im, cv::RNG::UNIFORM, 0, 256);
      const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {w, w});
      erode_u8(im, w, tmp, ours);
      cv::erode(im, theirs, k);
      EXPECT_EQ(cv::norm(ours, theirs, cv::NORM_INF), 0) << s << " window " << w << " erode";
      dilate_u8(im, w, tmp, ours);
      cv::dilate(im, theirs, k);
      EXPECT_EQ(cv::norm(ours, theirs, cv::NORM_INF), 0) << s << " window " << w << " dilate";
      cv::Mat in_place = im.clone();
      dilate_u8(in_place, w, tmp, in_place);
      EXPECT_EQ(cv::norm(in_place, theirs, cv::NORM_INF), 0) << s << " window " << w << " dilate in place";
    }
  MorphScratch tmp;
  cv::Mat out;
  EXPECT_THROW(erode_u8(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), 4, tmp, out), Error);
  EXPECT_THROW(dilate_u8(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0)), 3, tmp, out), Error);
  EXPECT_THROW(dilate_u8(cv::Mat(), 3, tmp, out), Error);
}

namespace {
// An FPV OSD over a 480×300 frame: readouts at the top and bottom and a crosshair, in `ink`, with
// or without a dark outline, in one of two fonts.
void draw_osd(cv::Mat& bgr, cv::Scalar ink, bool outline, int font) {
  const char* texts[] = {"12.6V", "ALT 120m", "RSSI 87", "04:31"};
  const cv::Point at[] = {{20, 24}, {330, 30}, {40, 280}, {360, 272}};
  for (int i = 0; i < 4; ++i) {
    if (outline) cv::putText(bgr, texts[i], at[i], font, 0.6, {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(bgr, texts[i], at[i], font, 0.6, ink, 1, cv::LINE_AA);
  }
  cv::line(bgr, {200, 150}, {230, 150}, ink, 1, cv::LINE_AA);
  cv::line(bgr, {250, 150}, {280, 150}, ink, 1, cv::LINE_AA);
  cv::line(bgr, {240, 130}, {240, 143}, ink, 1, cv::LINE_AA);
}

cv::Mat processing_gray(const cv::Mat& bgr) {
  cv::Mat gray, small;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  return to_processing_size(gray, 160, small).clone();
}
}  // namespace

// Rendered views (a clear horizon, a thin sky, nose down over fields) with and without an OSD:
// without one, next to nothing is taken as a glyph; with one, the pixels the OSD changed are
// found and filled back to near the scene's own levels, and no pixel outside the mask moves.
TEST(Glyphs, AnOsdIsFoundAndFilledAndTheSceneIsLeft) {
  const CameraModel cam = test::test_camera();
  SceneParams scene;  // the renderer's default: textured fields, clouds, haze, noise
  const Attitude views[] = {{8, -4}, {-25, -18}, {15, 10}, {0, -40}};
  const int window = 3;
  GlyphWorkspace ws;
  for (const Attitude& a : views)
    for (int style = 0; style < 4; ++style) {
      const cv::Mat bgr = render_forward(cam, a, 30, {0, 0}, scene).bgr;
      const cv::Mat clean = processing_gray(bgr);
      const int scene_strokes = find_glyphs(clean, window, 32, ws);
      EXPECT_LE(scene_strokes, int(0.003 * clean.total())) << "roll " << a.roll_deg << " pitch " << a.pitch_deg;
      cv::Mat with_osd = bgr.clone();
      draw_osd(with_osd, style % 2 ? cv::Scalar(60, 240, 250) : cv::Scalar(255, 255, 255), style / 2 == 1,
               style / 2 ? cv::FONT_HERSHEY_SIMPLEX : cv::FONT_HERSHEY_PLAIN);
      const cv::Mat g = processing_gray(with_osd);
      find_glyphs(g, window, 32, ws);
      cv::Mat filled;
      fill_glyphs(g, window, ws, filled);
      double before = 0, after = 0;
      int changed = 0, found = 0, moved_outside = 0;
      for (int y = 0; y < g.rows; ++y)
        for (int x = 0; x < g.cols; ++x) {
          const int c = clean.at<uint8_t>(y, x), o = g.at<uint8_t>(y, x), f = filled.at<uint8_t>(y, x);
          const bool masked = ws.mask.at<uint8_t>(y, x) != 0;
          moved_outside += !masked && f != o;
          if (std::abs(o - c) < 32) continue;  // the OSD did not change this pixel much
          ++changed;
          found += masked;
          before += std::abs(o - c);
          after += std::abs(f - c);
        }
      const std::string what = "roll " + std::to_string(a.roll_deg) + " pitch " + std::to_string(a.pitch_deg) +
                               " style " + std::to_string(style);
      ASSERT_GT(changed, 20) << what;
      EXPECT_EQ(moved_outside, 0) << what;
      EXPECT_GE(found, 0.6 * changed) << what;
      EXPECT_LE(after, 0.4 * before) << what;
    }
}

TEST(Glyphs, TheWindowIsOddAndAtLeastThree) {
  EXPECT_EQ(glyph_window_px(0.02, {160, 100}), 3);
  EXPECT_EQ(glyph_window_px(0.02, {480, 300}), 9);
  EXPECT_EQ(glyph_window_px(0.001, {160, 100}), 3);
  cv::Mat out;
  GlyphWorkspace ws;
  const cv::Mat g(20, 20, CV_8UC1, cv::Scalar(100));
  EXPECT_THROW(find_glyphs(g, 4, 32, ws), Error);
  find_glyphs(g, 3, 32, ws);
  EXPECT_EQ(cv::countNonZero(ws.mask), 0);
  EXPECT_THROW(fill_glyphs(g, 3, ws, const_cast<cv::Mat&>(g)), Error);
}

// Thin skies under an OSD (Views::kThinSky: 2–10 % of the frame is sky, often where the readouts
// are drawn), two rendered sets: with the glyphs filled in, more lines pass and no more fail;
// without the filter, the text's strokes join the sky's edge or are taken for it on some views.
TEST(Glyphs, AnOsdOverAThinSkyDoesNotMisleadTheDetector) {
  int passed[2] = {0, 0}, wrong[2] = {0, 0};
  for (uint64_t seed : {1201, 1203}) {
    test::TempDir dir("glyphs_thin_sky_osd");
    SimOptions o;
    o.frames = 60;
    o.seed = seed;
    o.views = Views::kThinSky;
    o.osd = true;
    o.scene.supersample = 1;
    const auto rows = simulate_dataset(dir.path.string(), o);
    const auto labels = read_labels((dir.path / "label.csv").string());
    for (bool glyphs : {false, true}) {
      ghld::GhldParams p = ghld::GhldParams::tuned();
      p.glyphs.enabled = glyphs;
      ghld::GhldDetector det(p);
      for (size_t i = 0; i < rows.size(); ++i) {
        const cv::Mat img = cv::imread((dir.path / "images" / rows[i].filename).string());
        const Detection d = det.detect(img);
        if (!d.has_horizon) continue;
        const bool pass = line_errors(d.line, labels[i].line(img.size()), img.size()).pass;
        passed[glyphs] += pass;
        wrong[glyphs] += !pass;
      }
    }
  }
  std::printf("without the glyph filter: %d passed, %d wrong; with it: %d passed, %d wrong\n", passed[0], wrong[0],
              passed[1], wrong[1]);
  EXPECT_GE(passed[1], passed[0] + 2);
  EXPECT_LE(wrong[1], wrong[0]);
  EXPECT_LE(wrong[1], 1);
}
