// The library's edges: frame sources (image files, folders, videos, errors that do not stop a
// batch) and the per-frame writers (the contract's columns, CSV quoting, JSONL types).
#include "horizon/csv.hpp"
#include "horizon/frame_source.hpp"
#include "horizon/writer.hpp"
#include "test_util.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <fstream>
#include <functional>
#include <sstream>

using namespace horizon;
namespace fs = std::filesystem;

namespace {
cv::Mat frame_with_level(int v) { return cv::Mat(24, 32, CV_8UC3, cv::Scalar(v, v, v)); }

std::string read_all(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<Frame> read_every_frame(FrameSource& src) {
  std::vector<Frame> out;
  Frame f;
  while (src.next(f)) out.push_back(f);
  return out;
}
}  // namespace

TEST(FrameSource, FolderInNameOrderWithTimesAndABadFileInTheMiddle) {
  test::TempDir d("frames");
  cv::imwrite((d.path / "b.png").string(), frame_with_level(20));
  cv::imwrite((d.path / "a.png").string(), frame_with_level(10));
  std::ofstream(d.path / "c.png") << "not an image";
  cv::imwrite((d.path / "d.png").string(), frame_with_level(40));
  std::ofstream(d.path / "notes.txt") << "ignored: not an image name";
  FrameSource src({d.path.string()}, 10.0);
  const auto frames = read_every_frame(src);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(fs::path(frames[0].file).filename(), "a.png");
  EXPECT_EQ(frames[0].bgr.at<cv::Vec3b>(0, 0)[0], 10);
  EXPECT_EQ(fs::path(frames[1].file).filename(), "b.png");
  EXPECT_NEAR(frames[1].t_s, 0.1, 1e-12);  // index / fps
  EXPECT_TRUE(frames[2].bgr.empty());
  EXPECT_NE(frames[2].error.find("c.png"), std::string::npos) << frames[2].error;
  EXPECT_EQ(frames[3].index, 3);  // the batch went on
  EXPECT_EQ(frames[3].bgr.at<cv::Vec3b>(0, 0)[0], 40);
  for (const auto& f : frames) EXPECT_EQ(f.source, d.path.string());
}

TEST(FrameSource, MissingInputsAndEmptyFoldersAreOneErrorFrameEach) {
  test::TempDir d("missing");
  fs::create_directories(d.path / "empty");
  cv::imwrite((d.path / "one.png").string(), frame_with_level(7));
  FrameSource src({(d.path / "nope.png").string(), (d.path / "empty").string(), (d.path / "one.png").string()});
  const auto frames = read_every_frame(src);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_NE(frames[0].error.find("no such file"), std::string::npos) << frames[0].error;
  EXPECT_NE(frames[1].error.find("no images"), std::string::npos) << frames[1].error;
  EXPECT_TRUE(frames[2].error.empty());
  EXPECT_EQ(frames[2].t_s, -1);  // no --fps: no time for an image file
}

TEST(FrameSource, LazyImagesAreDecodedByTheCaller) {
  test::TempDir d("lazy");
  cv::imwrite((d.path / "x.png").string(), frame_with_level(99));
  FrameSource src({d.path.string()});
  src.set_lazy_images(true);
  Frame f;
  ASSERT_TRUE(src.next(f));
  EXPECT_TRUE(f.lazy);
  EXPECT_TRUE(f.bgr.empty());
  f.decode();
  ASSERT_FALSE(f.bgr.empty());
  EXPECT_EQ(f.bgr.at<cv::Vec3b>(5, 5)[2], 99);
  EXPECT_FALSE(src.next(f));
}

// A frame carries what its file's format told of its band, decoded at once or by the caller, and
// a recycled Frame does not keep the previous file's.
TEST(FrameSource, A16BitGreyFrameTellsItsBand) {
  test::TempDir d("format_band");
  cv::imwrite((d.path / "a.png").string(), cv::Mat(30, 40, CV_16UC1, cv::Scalar(21000)));
  cv::imwrite((d.path / "b.png").string(), frame_with_level(99));
  cv::imwrite((d.path / "c.png").string(), cv::Mat(30, 40, CV_8UC1, cv::Scalar(80)));
  for (bool lazy : {false, true}) {
    FrameSource src({d.path.string()});
    src.set_lazy_images(lazy);
    Frame f;
    std::vector<SpectralBand> told;
    while (src.next(f)) {
      f.decode();
      ASSERT_TRUE(f.error.empty()) << f.error;
      EXPECT_EQ(f.bgr.type(), CV_8UC3);
      told.push_back(f.format_band);
    }
    EXPECT_EQ(told, (std::vector<SpectralBand>{SpectralBand::kThermal, SpectralBand::kUnknown, SpectralBand::kUnknown}))
        << (lazy ? "decoded by the caller" : "decoded by the source");
  }
}

namespace {
// A 40-frame MJPG video of noise (so each frame's packet is large), damaged by `damage` on its
// bytes; returns the decoded frames and the error rows FrameSource gives for it.
struct VideoReadout {
  int decoded = 0, errors = 0, rows = 0;
  std::string first_error;
};
VideoReadout read_damaged(const fs::path& dir, const std::function<void(std::string&)>& damage) {
  const std::string path = (dir / "clip.avi").string();
  {
    cv::VideoWriter vw(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, {64, 48});
    cv::Mat f(48, 64, CV_8UC3);
    cv::RNG rng(5);
    for (int i = 0; i < 40; ++i) {
      rng.fill(f, cv::RNG::UNIFORM, 0, 256);
      vw.write(f);
    }
  }
  std::string bytes = read_all(path);
  damage(bytes);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  FrameSource src({path});
  Frame f;
  VideoReadout r;
  while (src.next(f)) {
    EXPECT_EQ(f.index, r.rows++);
    if (f.error.empty()) {
      ++r.decoded;
    } else if (r.errors++ == 0) {
      r.first_error = f.error;
    }
  }
  return r;
}
}  // namespace

// One damaged packet costs its frame, not the rest of the video: reading goes on past it, every
// frame the container promises gets a row, and those that cannot be decoded are error rows.
TEST(FrameSource, ADamagedVideoLosesOnlyTheFramesItCannotDecode) {
  test::TempDir d("damaged");
  const VideoReadout clean = read_damaged(d.path, [](std::string&) {});
  EXPECT_EQ(clean.decoded, 40);
  EXPECT_EQ(clean.errors, 0);
  // A fifth of the file zeroed in its middle.
  const VideoReadout zeroed = read_damaged(d.path, [](std::string& b) {
    std::fill(b.begin() + long(b.size() * 4 / 10), b.begin() + long(b.size() * 6 / 10), '\0');
  });
  EXPECT_GE(zeroed.rows, 38);  // every promised frame, but for the slack of an estimated count
  EXPECT_LE(zeroed.rows, 40);
  EXPECT_GE(zeroed.decoded, 40 - 8 - 2) << zeroed.first_error;
  EXPECT_GE(zeroed.errors, 1);
  EXPECT_NE(zeroed.first_error.find("cannot be decoded"), std::string::npos) << zeroed.first_error;
  // Cut in half: the frames past the cut are error rows, up to the container's count (less the
  // two frames an estimated count may be over).
  const VideoReadout cut = read_damaged(d.path, [](std::string& b) { b.resize(b.size() / 2); });
  EXPECT_EQ(cut.rows, 38);
  EXPECT_GE(cut.decoded, 18);
  EXPECT_LE(cut.decoded, 21);
  EXPECT_EQ(cut.decoded + cut.errors, 38);
}

TEST(FrameSource, VideoFramesWithTimestampsAndPrefetchKeepsTheOrder) {
  test::TempDir d("video");
  const std::string path = (d.path / "clip.avi").string();
  {
    cv::VideoWriter vw(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, {32, 24});
    ASSERT_TRUE(vw.isOpened());
    for (int i = 0; i < 6; ++i) vw.write(frame_with_level(30 * i));
  }
  EXPECT_TRUE(FrameSource::is_video_path(path));
  FrameSource src({path});
  PrefetchedFrames ahead(src, 2);
  Frame f;
  int n = 0;
  while (ahead.next(f)) {
    ASSERT_TRUE(f.error.empty()) << f.error;
    EXPECT_EQ(f.index, n);
    EXPECT_NEAR(f.bgr.at<cv::Vec3b>(12, 16)[1], 30 * n, 6);  // MJPG is lossy
    EXPECT_NEAR(f.t_s, n / 25.0, 1e-3);
    ++n;
  }
  EXPECT_EQ(n, 6);
}

TEST(RowWriter, CsvQuotesTextAndKeepsTheContractFirst) {
  test::TempDir d("csv");
  const fs::path out = d.path / "rows.csv";
  std::vector<std::string> cols = contract_columns();
  cols.push_back("reason");
  {
    RowWriter w(out.string(), cols);
    Frame f;
    f.source = "in,put.mp4";
    f.index = 3;
    FrameResult r;  // no horizon
    r.ms = 1.25;
    auto v = contract_values(f, &r);
    v.push_back("say \"no\", twice");
    w.write(v);
    EXPECT_THROW(w.write({"too", "few"}), Error);
  }
  const std::string text = read_all(out);
  EXPECT_EQ(text,
            "source,frame,has_horizon,x1,y1,x2,y2,roll_deg,pitch_deg,confidence,ms,reason\n"
            "\"in,put.mp4\",3,0,,,,,,,,1.250,\"say \"\"no\"\", twice\"\n");
}

TEST(RowWriter, JsonlHasNullsNumbersAndEscapedText) {
  test::TempDir d("jsonl");
  const fs::path out = d.path / "rows.jsonl";
  {
    RowWriter w(out.string(), {"source", "roll_deg", "pitch_deg", "reason"});
    w.write({"a\\b.png", "-1.500", "", "line\nbreak"});
  }
  EXPECT_EQ(read_all(out),
            "{\"source\":\"a\\\\b.png\",\"roll_deg\":-1.500,\"pitch_deg\":null,\"reason\":\"line\\nbreak\"}\n");
  EXPECT_THROW(RowWriter((d.path / "no/such/dir/x.csv").string(), {"a"}), Error);
}

TEST(RowWriter, NumbersHaveNoNegativeZeroAndNaNIsEmpty) {
  EXPECT_EQ(format_number(-0.0004, 3), "0.000");
  EXPECT_EQ(format_number(-0.0006, 3), "-0.001");
  EXPECT_EQ(format_number(std::nan(""), 3), "");
  EXPECT_EQ(format_number(12.3456, 2), "12.35");
}

// Any file name survives the output: a newline is kept inside a quoted CSV cell (and read back),
// and bytes that are not UTF-8 become \u00XX, so that each JSONL line stays valid JSON.
TEST(RowWriter, OddFileNamesSurviveCsvAndJsonl) {
  test::TempDir d("names");
  const std::string name = "a,b\n\"c\"\xE9.png";
  {
    RowWriter csv((d.path / "t.csv").string(), {"source", "frame"});
    csv.write({name, "1"});
    csv.flush();
    RowWriter jsonl((d.path / "t.jsonl").string(), {"source", "frame"});
    jsonl.write({name, "1"});
    jsonl.flush();
  }
  const CsvTable t = read_csv((d.path / "t.csv").string(), "test table");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.cell(0, t.column("source")), name);
  EXPECT_EQ(t.cell(0, t.column("frame")), "1");
  const std::string line = read_all(d.path / "t.jsonl");
  EXPECT_NE(line.find("a,b\\n\\\"c\\\"\\u00e9.png"), std::string::npos) << line;
  for (unsigned char c : line) EXPECT_LT(c, 0x80) << "a raw non-UTF-8 byte in the JSON line";
}

TEST(Csv, NumbersAreParsedOrNamedAsWrong) {
  test::TempDir d("csvnum");
  const fs::path p = d.path / "t.csv";
  std::ofstream(p) << "t_s,roll_deg\n0.5,\n\"1.5\",abc\n";
  const CsvTable t = read_csv(p.string(), "test table");
  EXPECT_DOUBLE_EQ(t.number(0, t.column("t_s"), -1), 0.5);
  EXPECT_DOUBLE_EQ(t.number(0, t.column("roll_deg"), -1), -1);  // empty: the fallback
  EXPECT_DOUBLE_EQ(t.number(1, t.column("t_s"), -1), 1.5);
  EXPECT_DOUBLE_EQ(t.number(1, t.column("pitch_deg"), -7), -7);  // absent column: the fallback
  try {
    t.number(1, t.column("roll_deg"), 0);
    FAIL() << "text is not a number";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("t.csv: line 3, column roll_deg: 'abc'"), std::string::npos) << m;
  }
}
