// The `horizon` command line: the CSV contract, JSONL, batches with a bad frame, exit codes.
#include "horizon/sim.hpp"
#include "test_util.hpp"

#include <gtest/gtest-spi.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <fstream>
#include <sstream>

using namespace horizon;

namespace {
struct Result {
  int status = -1;
  std::string out, err;
};
Result run(const std::string& args, const std::filesystem::path& dir) {
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string(HORIZON_CLI) + " " + args + " > " + out.string() + " 2> " + err.string();
  const int rc = std::system(cmd.c_str());
  Result r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::stringstream a, b;
  a << std::ifstream(out).rdbuf();
  b << std::ifstream(err).rdbuf();
  r.out = a.str();
  r.err = b.str();
  // A table on stdout (detect, heading, eval rows) is held to the output contract.
  const std::string head = r.out.substr(0, r.out.find('\n'));
  if (head.find("roll_deg") != std::string::npos || head.find("heading_deg") != std::string::npos)
    test::expect_sane_csv(out.string());
  return r;
}
// One CSV line's cells, as RFC 4180 writes them: a quoted cell may hold commas and doubled quotes.
std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> v(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted && ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      v.back() += '"';
      ++i;
    } else if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      v.emplace_back();
    } else {
      v.back() += ch;
    }
  }
  return v;
}
std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) rows.push_back(line.empty() ? std::vector<std::string>{} : csv_cells(line));
  return rows;
}
const std::vector<std::string> kContract{"source", "frame",    "has_horizon", "x1",         "y1", "x2",
                                         "y2",     "roll_deg", "pitch_deg",   "confidence", "ms"};
}  // namespace

TEST(Cli, SimulateThenDetectFollowsTheCsvContract) {
  test::TempDir d("cli");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 4 --seed 2 --max-roll 40", d.path).status, 0);
  const auto truth = read_truth_csv((d.path / "sim" / "truth.csv").string());
  ASSERT_EQ(truth.size(), 4u);
  const Result r = run("detect " + (d.path / "sim" / "images").string() + " --camera " +
                           (d.path / "sim" / "camera.yaml").string() + " --out - -q",
                       d.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 5u);
  ASSERT_GE(rows[0].size(), kContract.size());
  for (size_t i = 0; i < kContract.size(); ++i) EXPECT_EQ(rows[0][i], kContract[i]);
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][0], (d.path / "sim" / "images").string());
    EXPECT_EQ(rows[i][1], std::to_string(i - 1));
    EXPECT_EQ(rows[i][2], "1");
    EXPECT_NEAR(std::stod(rows[i][7]), truth[i - 1].attitude.roll_deg, 0.5);
    EXPECT_NEAR(std::stod(rows[i][8]), truth[i - 1].attitude.pitch_deg, 1.5);
    EXPECT_GT(std::stod(rows[i][10]), 0.0);  // ms
  }
}

TEST(Cli, JsonlOutput) {
  test::TempDir d("jsonl");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 2", d.path).status, 0);
  const auto out = d.path / "rows.jsonl";
  ASSERT_EQ(
      run("detect " + (d.path / "sim" / "images" / "frame_000001.png").string() + " --out " + out.string(), d.path)
          .status,
      0);
  std::ifstream f(out);
  std::string line;
  ASSERT_TRUE(std::getline(f, line));
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["frame"], 0);
  EXPECT_EQ(j["has_horizon"], 1);
  EXPECT_TRUE(j["roll_deg"].is_number());
  EXPECT_FALSE(std::getline(f, line));
}

TEST(Cli, ALineUnderMinConfidenceIsACandidateInTheOutput) {
  test::TempDir d("candidate");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 1 --max-roll 30", d.path).status, 0);
  const std::string img = (d.path / "sim" / "images" / "frame_000000.png").string();
  const auto out = d.path / "rows.jsonl";
  ASSERT_EQ(run("detect " + img + " --min-confidence 1 --out " + out.string(), d.path).status, 0);
  std::ifstream f(out);
  std::string line;
  ASSERT_TRUE(std::getline(f, line));
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["has_horizon"], 0);
  EXPECT_TRUE(j["roll_deg"].is_null());
  EXPECT_TRUE(j["x1"].is_null());
  EXPECT_EQ(j["reason_code"], "low_confidence");
  EXPECT_TRUE(j["candidate_roll_deg"].is_number()) << line;
  EXPECT_TRUE(j["candidate_x1"].is_number()) << line;
  EXPECT_LT(j["candidate_confidence"].get<double>(), 1.0);
  // At the default threshold the same frame is a horizon and the candidate columns are empty.
  const Result r = run("detect " + img + " --out - -q", d.path);
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 2u);
  const auto& head = rows[0];
  const size_t c = size_t(std::find(head.begin(), head.end(), "candidate_roll_deg") - head.begin());
  ASSERT_LT(c, head.size());
  EXPECT_EQ(rows[1][2], "1");
  EXPECT_EQ(rows[1][c], "");
  const Result bad = run("detect " + img + " --min-confidence 2", d.path);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("--min-confidence"), std::string::npos) << bad.err;
}

TEST(Cli, ABadFrameIsReportedAndTheBatchGoesOn) {
  test::TempDir d("batch");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 3", d.path).status, 0);
  const auto imgs = d.path / "sim" / "images";
  std::ofstream(imgs / "frame_000001b.png") << "garbage";  // sorts between frames 1 and 2
  const Result r = run("detect " + imgs.string() + " " + (d.path / "missing.png").string() + " --out - -q", d.path);
  EXPECT_EQ(r.status, 1) << "the exit status must say that a frame failed";
  EXPECT_NE(r.err.find("frame_000001b.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 1u + 4u + 1u);
  int detected = 0;
  for (size_t i = 1; i < rows.size(); ++i) detected += rows[i][2] == "1";
  EXPECT_EQ(detected, 3);
  EXPECT_EQ(rows[3][2], "");  // the unreadable frame: nothing is known, nothing is made up
}

TEST(Cli, BadCameraFileExitsWithAClearMessage) {
  test::TempDir d("cam");
  std::ofstream(d.path / "cam.yaml")
      << "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [0, 0, 320, 0, 0, 240, 0, 0, 1]\n";
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 1", d.path).status, 0);
  const Result r =
      run("detect " + (d.path / "sim" / "images").string() + " --camera " + (d.path / "cam.yaml").string(), d.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("cam.yaml"), std::string::npos) << r.err;
}

TEST(Cli, DemoRunsAndWritesItsOutputs) {
  test::TempDir d("demo");
  const Result r = run("demo --frames 12 -q --out " + (d.path / "demo").string(), d.path);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("roll  error: RMSE"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(d.path / "demo" / "attitude.csv"));
  EXPECT_GT(std::filesystem::file_size(d.path / "demo" / "overlay.avi"), 1000u);
}

TEST(Cli, EnhanceWritesDehazedImagesAndQualityFigures) {
  test::TempDir d("enhance");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 2 --visibility 1000", d.path).status, 0);
  const Result r =
      run("enhance " + (d.path / "sim" / "images").string() + " --out " + (d.path / "enh").string(), d.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0][0], "file");
  EXPECT_EQ(rows[0][1], "entropy_before");
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_GT(std::stod(rows[i][2]), std::stod(rows[i][1])) << "entropy must rise on a hazy frame";
    EXPECT_TRUE(std::filesystem::exists(rows[i].back()));
  }
}

TEST(Cli, HsvMethodAbstainsOnOvercastAndDetectsUnderBlueSky) {
  test::TempDir d("hsvcli");
  ASSERT_EQ(run("simulate " + (d.path / "grey").string() + " --frames 2 --overcast --max-pitch 5", d.path).status, 0);
  const Result g = run("detect " + (d.path / "grey" / "images").string() + " --method hsv -q", d.path);
  ASSERT_EQ(g.status, 0) << g.err;
  const auto grey_rows = parse_csv(g.out);
  ASSERT_EQ(grey_rows.size(), 3u);
  for (size_t i = 1; i < grey_rows.size(); ++i) EXPECT_EQ(grey_rows[i][2], "0");
  ASSERT_EQ(run("simulate " + (d.path / "blue").string() + " --frames 2 --max-pitch 5 --seed 4", d.path).status, 0);
  const Result b = run("detect " + (d.path / "blue" / "images").string() + " --method hsv --dehaze -q", d.path);
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(parse_csv(b.out).size(), 3u);
}

TEST(Cli, ParallelDetectWritesTheSameRowsInFrameOrder) {
  test::TempDir d("parallel");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 9 --seed 8", d.path).status, 0);
  std::ofstream(d.path / "sim" / "images" / "frame_000004b.png") << "broken";
  const std::string in = (d.path / "sim" / "images").string();
  const Result one = run("detect " + in + " --threads 1 -q", d.path);
  const Result two = run("detect " + in + " --threads 2 -q --timing", d.path);
  EXPECT_EQ(one.status, 1);
  EXPECT_EQ(two.status, 1);
  // --timing reports the frame loop (the broken frame counts: it has its row).
  EXPECT_NE(two.err.find("horizon detect: 10 frames in "), std::string::npos) << two.err;
  EXPECT_NE(two.err.find("2 workers)"), std::string::npos) << two.err;
  EXPECT_EQ(one.err.find("frames in "), std::string::npos) << "no timing unless asked";
  auto strip_ms = [](const std::string& text) {  // the ms and latency_ms columns differ run to run
    auto rows = parse_csv(text);
    for (auto& r : rows) {
      if (r.size() > 10) r[10] = "";
      if (!r.empty()) r.back() = "";  // latency_ms, the last column
    }
    return rows;
  };
  const auto a = strip_ms(one.out), b = strip_ms(two.out);
  ASSERT_EQ(a.size(), 11u);
  EXPECT_EQ(a, b);
  for (size_t i = 1; i < b.size(); ++i) EXPECT_EQ(b[i][1], std::to_string(i - 1));
}

TEST(Cli, HeadingBatchFromSimulatedSkies) {
  test::TempDir d("sky");
  ASSERT_EQ(run("simulate " + (d.path / "sky").string() + " --sky --frames 3 --seed 2 --width 160 --height 128", d.path)
                .status,
            0);
  // A fourth row whose images are missing: reported, the batch goes on.
  std::ofstream(d.path / "sky" / "batch.csv", std::ios::app)
      << "nope0.png,nope45.png,nope90.png,nope135.png,2026-06-21T10:00:00Z,48,11,0,0\n";
  const Result r =
      run("heading --batch " + (d.path / "sky" / "batch.csv").string() + " --camera " +
              (d.path / "sky" / "camera.yaml").string() + " --truth " + (d.path / "sky" / "truth.csv").string(),
          d.path);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("nope0.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("heading RMSE over 3 rows"), std::string::npos) << r.err;
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 5u);
  const std::vector<std::string> head{"row",
                                      "heading_deg",
                                      "heading_sigma_deg",
                                      "heading_uncompensated_deg",
                                      "sun_azimuth_deg",
                                      "sun_elevation_deg",
                                      "sun_elevation_fitted_deg",
                                      "dop",
                                      "residual_deg",
                                      "pixels",
                                      "ms",
                                      "reason",
                                      "reason_code"};
  ASSERT_EQ(rows[0].size(), head.size());
  for (size_t i = 0; i < head.size(); ++i) EXPECT_EQ(rows[0][i], head[i]);
  // The error tables by sun elevation and by tilt, with the 1σ's coverage.
  EXPECT_NE(r.err.find("| sun elevation | rows | answered | RMSE (°) | max (°) | within 1σ | within 2σ |"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("| tilt |"), std::string::npos) << r.err;
  for (int i = 1; i <= 3; ++i) {
    const double sigma = std::stod(rows[size_t(i)][2]);
    EXPECT_GT(sigma, 0) << "row " << i - 1;
    EXPECT_LT(sigma, 1.0) << "row " << i - 1;
  }
  std::ifstream tf(d.path / "sky" / "truth.csv");
  std::string line;
  std::getline(tf, line);
  for (int i = 1; i <= 3; ++i) {
    std::getline(tf, line);
    const double truth = std::stod(parse_csv(line)[0][1]);
    EXPECT_LT(std::fabs(std::remainder(std::stod(rows[size_t(i)][1]) - truth, 360.0)), 1.0) << "row " << i - 1;
  }
  EXPECT_EQ(rows[4][0], "3");
  EXPECT_EQ(rows[4][1], "");
  // A heading whose 1σ exceeds --max-sigma is not given, and the row says why.
  const Result strict = run("heading --batch " + (d.path / "sky" / "batch.csv").string() + " --max-sigma 1e-6", d.path);
  EXPECT_EQ(strict.status, 1);
  const auto strict_rows = parse_csv(strict.out);
  ASSERT_EQ(strict_rows.size(), 5u);
  for (size_t i = 1; i <= 3; ++i) {
    EXPECT_EQ(strict_rows[i][1], "") << "row " << i - 1;
    EXPECT_NE(strict_rows[i][2], "") << "the σ that refused it, row " << i - 1;
    EXPECT_EQ(strict_rows[i][12], "heading_uncertain") << "row " << i - 1;
  }
  EXPECT_NE(strict.err.find("heading 1 sigma"), std::string::npos) << strict.err;
  EXPECT_EQ(run("heading --batch " + (d.path / "sky" / "batch.csv").string() + " --max-sigma -1", d.path).status, 2);
  // Without roll and pitch the tilt compensation cannot run: said, not silently skipped.
  std::ofstream(d.path / "sky" / "level.csv") << "mosaic,time_utc,lat_deg,lon_deg\nm.png,2026-06-21T10:00:00Z,48,11\n";
  const Result level = run("heading --batch " + (d.path / "sky" / "level.csv").string(), d.path);
  EXPECT_EQ(level.status, 2);
  EXPECT_NE(level.err.find("roll_deg/pitch_deg"), std::string::npos) << level.err;
}

TEST(Cli, FilteredSequenceAddsRawAndGatedColumns) {
  test::TempDir d("filter");
  ASSERT_EQ(run("simulate " + (d.path / "fl").string() +
                    " --flight --frames 40 --fps 30 --gap 0.5 --gap-duration 0.3 --seed 3",
                d.path)
                .status,
            0);
  const std::string in = (d.path / "fl" / "images").string(), cam = (d.path / "fl" / "camera.yaml").string();
  // A folder without --fps has no time steps for the filter: every frame says so.
  const Result no_fps = run("detect " + in + " --filter kalman -q", d.path);
  EXPECT_EQ(no_fps.status, 1);
  EXPECT_NE(no_fps.err.find("--fps"), std::string::npos);
  const Result k = run("detect " + in + " --fps 30 --camera " + cam + " --filter kalman --imu " +
                           (d.path / "fl" / "imu.csv").string() + " -q",
                       d.path);
  ASSERT_EQ(k.status, 0) << k.err;
  const auto rows = parse_csv(k.out);
  ASSERT_EQ(rows.size(), 41u);
  for (size_t i = 0; i < kContract.size(); ++i) EXPECT_EQ(rows[0][i], kContract[i]);
  EXPECT_EQ(rows[0][11], "roll_raw_deg");
  EXPECT_EQ(rows[0][12], "pitch_raw_deg");
  EXPECT_EQ(rows[0][13], "gated");
  const auto truth = read_truth_csv((d.path / "fl" / "truth.csv").string());
  int no_horizon = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_FALSE(rows[i][7].empty()) << "with the gyro every frame has an attitude (frame " << i - 1 << ")";
    EXPECT_NEAR(std::stod(rows[i][7]), truth[i - 1].attitude.roll_deg, 1.5);
    if (rows[i][2] == "0") {
      ++no_horizon;
      EXPECT_EQ(rows[i][11], "");  // no detection: the raw columns are empty
    }
  }
  EXPECT_GT(no_horizon, 0);
}

// Exit statuses as the README documents them, --version, and no silent CSV for an unknown
// output extension.
TEST(Cli, ExitStatusesVersionAndOutputFormats) {
  test::TempDir d("status");
  const Result v = run("--version", d.path);
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.out.rfind("horizon ", 0), 0u) << v.out;
  EXPECT_NE(v.out.find('.'), std::string::npos) << v.out;
  EXPECT_EQ(run("--help", d.path).status, 0);
  EXPECT_EQ(run("detect --no-such-option x.png", d.path).status, 2);
  EXPECT_EQ(run("detect", d.path).status, 2);                       // no input
  EXPECT_EQ(run("detect x.png --threads", d.path).status, 2);       // a missing value
  EXPECT_EQ(run("detect x.png --method magic", d.path).status, 2);  // not a choice
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 1", d.path).status, 0);
  const std::string img = (d.path / "sim" / "images" / "frame_000000.png").string();
  for (const char* ext : {".json", ".txt", ".cvs"}) {
    const auto out = d.path / (std::string("rows") + ext);
    const Result r = run("detect " + img + " --out " + out.string(), d.path);
    EXPECT_EQ(r.status, 2) << ext;
    EXPECT_NE(r.err.find("unknown output format"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << "nothing is written under an unknown format";
  }
  const auto upper = d.path / "ROWS.CSV";
  EXPECT_EQ(run("detect " + img + " --out " + upper.string(), d.path).status, 0);
  EXPECT_TRUE(std::filesystem::exists(upper));
}

// Rows on a pipe arrive as they are written, not when the process ends: the batch is held open
// by a FIFO named like an image (its decoding waits for a writer), and the first frame's row
// must reach the pipe meanwhile.
TEST(Cli, RowsOnAPipeArriveAsTheyAreWritten) {
  test::TempDir d("pipe");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 1", d.path).status, 0);
  // A FIFO named as a video: opening it waits for a writer, as a video piped in does.
  const auto fifo = d.path / "held.mkv";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string cmd = std::string(HORIZON_CLI) + " detect " +
                          (d.path / "sim" / "images" / "frame_000000.png").string() + " " + fifo.string() +
                          " --threads 1 -q --out - 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string got;
  pollfd pfd{fileno(p), POLLIN, 0};
  // The header and the first row, within 10 s (the FIFO keeps the process from ending).
  while (std::count(got.begin(), got.end(), '\n') < 2 && poll(&pfd, 1, 10000) > 0) {
    char buf[4096];
    const ssize_t k = read(pfd.fd, buf, sizeof buf);
    if (k <= 0) break;
    got.append(buf, size_t(k));
  }
  const std::string before_release = got;
  { std::ofstream release(fifo); }  // a writer opens and closes the FIFO: it holds no video, the batch ends
  char rest[4096];
  while (std::fgets(rest, sizeof rest, p)) got += rest;
  pclose(p);
  const auto rows = parse_csv(before_release);
  ASSERT_GE(rows.size(), 2u) << "the first row did not arrive while the batch was open; all output: " << got;
  EXPECT_EQ(rows[1][2], "1");
  EXPECT_EQ(parse_csv(got).size(), 3u) << "the held frame gets its own row once the FIFO is released";
}

// --overlay FILE.avi: one video, a frame per input frame at the input's size.
// An image path that is a FIFO (or another special file) is refused at once, with a reason,
// where reading it as an image would wait for a writer that may never come.
TEST(Cli, AFifoNamedAsAnImageIsRefusedWithoutWaiting) {
  test::TempDir d("fifo_png");
  const auto fifo = d.path / "frame.png";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const Result r = run("detect " + fifo.string() + " -q --out -", d.path);  // would block before
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  EXPECT_EQ(parse_csv(r.out).size(), 2u);
}

// Output that cannot be written stops the command with a message and exit 2, never exit 0 with
// the rows lost.
TEST(Cli, AFullDiskIsAnErrorNotASilentLoss) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  test::TempDir d("full");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 2", d.path).status, 0);
  const Result r = run("detect " + (d.path / "sim" / "images").string() + " -q --out /dev/full", d.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("/dev/full"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No space left"), std::string::npos) << r.err;
}

// SIGTERM (or SIGINT) mid-batch: the row being written is finished and flushed, every row of the
// file parses, and the exit status says which signal stopped it (128 + 15).
TEST(Cli, ASignalMidBatchLeavesOnlyWholeRows) {
  test::TempDir d("signal");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 20", d.path).status, 0);
  std::string inputs;
  for (int i = 0; i < 200; ++i) inputs += " " + (d.path / "sim" / "images").string();  // 4000 frames
  const auto out = d.path / "rows.csv";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = std::string("exec ") + HORIZON_CLI + " detect" + inputs + " --threads 1 -q --out " +
                            out.string() + " 2>/dev/null";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for rows past the header (the file is written in blocks), then stop the batch.
  for (int i = 0; i < 400 && (!std::filesystem::exists(out) || std::filesystem::file_size(out) < 20000); ++i)
    usleep(25000);
  kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed mid-row instead of stopping after it";
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  std::stringstream text;
  text << std::ifstream(out).rdbuf();
  const auto rows = parse_csv(text.str());
  ASSERT_GE(rows.size(), 3u);
  EXPECT_LT(rows.size(), 4001u) << "the batch ran to its end: the signal came too late to test";
  for (size_t i = 1; i < rows.size(); ++i) ASSERT_EQ(rows[i].size(), rows[0].size()) << "row " << i << " is cut";
  EXPECT_EQ(text.str().back(), '\n');
}

// More threads than cores are capped there with a warning, rather than failing to start.
TEST(Cli, ThreadsAreCappedAtTheCores) {
  test::TempDir d("threads");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 2", d.path).status, 0);
  const Result r = run("detect " + (d.path / "sim" / "images").string() + " --threads 100000 --out -", d.path);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("more than the"), std::string::npos) << r.err;
  EXPECT_EQ(parse_csv(r.out).size(), 3u);
}

// A JPEG cut short decodes (libjpeg fills the missing rows), so its row says so in `warning`.
TEST(Cli, ATruncatedJpegGetsAWarningOnItsRow) {
  test::TempDir d("cut_jpeg");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 1 --jpeg-quality 90", d.path).status, 0);
  const auto whole = d.path / "sim" / "images" / "frame_000000.jpg";
  std::stringstream bytes;
  bytes << std::ifstream(whole, std::ios::binary).rdbuf();
  const std::string b = bytes.str();
  std::ofstream(d.path / "cut.jpg", std::ios::binary) << b.substr(0, b.size() / 2);
  const Result r = run("detect " + whole.string() + " " + (d.path / "cut.jpg").string() + " -q --out -", d.path);
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 3u) << r.err;
  const auto col = std::find(rows[0].begin(), rows[0].end(), "warning") - rows[0].begin();
  ASSERT_LT(size_t(col), rows[0].size());
  EXPECT_EQ(rows[1][size_t(col)], "");
  EXPECT_NE(rows[2][size_t(col)].find("cut short"), std::string::npos) << rows[2][size_t(col)];
}

// Messages that name the option or input at fault, and outputs that fail before any row.
TEST(Cli, BadOptionValuesAndOutputsAreNamed) {
  test::TempDir d("named");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 3", d.path).status, 0);
  const std::string imgs = (d.path / "sim" / "images").string();
  const Result fps = run("detect " + imgs + " --fps -30 -q", d.path);
  EXPECT_EQ(fps.status, 2);
  EXPECT_NE(fps.err.find("--fps"), std::string::npos) << fps.err;
  EXPECT_EQ(fps.err.find("give --fps"), std::string::npos) << fps.err;
  // A band that is not one, and a thermal band for a method that reads a bright sky only: exit 2
  // before the header.
  const Result band = run("detect " + imgs + " -q --spectral-band lwir", d.path);
  EXPECT_EQ(band.status, 2);
  EXPECT_NE(band.err.find("--spectral-band"), std::string::npos) << band.err;
  const Result hsv = run("detect " + imgs + " -q --method hsv --spectral-band thermal", d.path);
  EXPECT_EQ(hsv.status, 2);
  EXPECT_NE(hsv.err.find("needs --method ghld"), std::string::npos) << hsv.err;
  EXPECT_EQ(hsv.out, "");
  // An overlay folder that cannot be written: exit 2 before any row.
  std::ofstream(d.path / "a_file") << "x";
  const Result ov = run("detect " + imgs + " -q --overlay " + (d.path / "a_file" / "sub").string(), d.path);
  EXPECT_EQ(ov.status, 2) << ov.err;
  EXPECT_NE(ov.err.find("cannot write overlays"), std::string::npos) << ov.err;
  EXPECT_EQ(ov.out, "");
  // Two inputs whose frames have the same names keep an overlay each.
  ASSERT_EQ(run("simulate " + (d.path / "sim2").string() + " --frames 1", d.path).status, 0);
  const Result two = run("detect " + imgs + " " + (d.path / "sim2" / "images").string() +
                             " -q --out /dev/null --overlay " + (d.path / "ov").string(),
                         d.path);
  EXPECT_EQ(two.status, 0) << two.err;
  EXPECT_TRUE(std::filesystem::exists(d.path / "ov" / "1_frame_000000_000000.jpg"));
  EXPECT_TRUE(std::filesystem::exists(d.path / "ov" / "2_frame_000000_000000.jpg"));
  // compare: an unknown plot extension before any work; rows that go back in time.
  const auto truth = (d.path / "sim" / "truth.csv").string();
  const Result plot = run("compare " + truth + " " + truth + " --plot " + (d.path / "p.xyz").string(), d.path);
  EXPECT_EQ(plot.status, 2) << plot.err;
  EXPECT_NE(plot.err.find("p.xyz"), std::string::npos) << plot.err;
  std::ofstream(d.path / "back.csv") << "frame,t_s,roll_deg,pitch_deg\n0,0.2,1,1\n1,0.1,1,1\n";
  const Result back = run("compare " + (d.path / "back.csv").string() + " " + truth, d.path);
  EXPECT_EQ(back.status, 2);
  EXPECT_NE(back.err.find("back in time"), std::string::npos) << back.err;
}

// An image over --max-pixels is refused from its header (PNG, JPEG), before it is decoded.
TEST(Cli, ImagesOverMaxPixelsAreRefusedBeforeDecoding) {
  test::TempDir d("maxpx");
  ASSERT_EQ(run("simulate " + (d.path / "png").string() + " --frames 1", d.path).status, 0);
  ASSERT_EQ(run("simulate " + (d.path / "jpg").string() + " --frames 1 --jpeg-quality 80", d.path).status, 0);
  const std::string png = (d.path / "png" / "images" / "frame_000000.png").string(),
                    jpg = (d.path / "jpg" / "images" / "frame_000000.jpg").string();
  const Result small = run("detect " + png + " " + jpg + " --max-pixels 100000 -q --out -", d.path);
  EXPECT_EQ(small.status, 1);
  const auto rows = parse_csv(small.out);
  ASSERT_EQ(rows.size(), 3u);
  for (size_t i : {1u, 2u}) EXPECT_EQ(rows[i][2], "") << "row " << i;
  EXPECT_NE(small.err.find("144000 pixels is more than --max-pixels 100000"), std::string::npos) << small.err;
  EXPECT_EQ(run("detect " + png + " " + jpg + " --max-pixels 144000 -q --out /dev/null", d.path).status, 0);
  // A header claiming sides of 2³² − 1 (found by fuzz_decode_detect: their product overflowed) is
  // refused as too large, before any decoding.
  std::string huge = "\x89PNG\r\n\x1a\n";
  huge += std::string("\0\0\0\rIHDR", 8) + std::string(8, '\xff') + std::string(13, '\0');
  std::ofstream(d.path / "huge.png", std::ios::binary) << huge;
  const Result h = run("detect " + (d.path / "huge.png").string() + " -q --out /dev/null", d.path);
  EXPECT_EQ(h.status, 1);
  EXPECT_NE(h.err.find("is more than --max-pixels"), std::string::npos) << h.err;
}

// The sun is rendered in visible light only: a thermal set with it is refused, with the reason.
TEST(Cli, TheSunInViewOfAThermalCameraIsRefused) {
  test::TempDir d("sun");
  const Result r = run("simulate " + (d.path / "sim").string() + " --frames 1 --thermal --sun-in-view", d.path);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("visible light only"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d.path / "sim" / "images" / "frame_000000.png"));
}

// Whatever the scene, the lens or the filter, a row holds no NaN or inf, its roll lies in
// (−180, 180] and its pitch in [−90, 90], raw, filtered and candidate alike.
TEST(Cli, EveryRowsNumbersAreFiniteAndInRange) {
  test::TempDir d("ranges");
  const std::vector<std::string> sets{"--thermal --surface sea",
                                      "--no-horizon",
                                      "--lens fisheye --hfov 150",
                                      "--thin-sky --osd --letterbox",
                                      "--sun-in-view --dusk",
                                      "--flight --fps 30",
                                      "--lens fisheye --hfov 160 --thin-sky"};
  std::vector<std::string> outputs;
  for (size_t k = 0; k < sets.size(); ++k) {
    const auto dir = d.path / ("s" + std::to_string(k));
    ASSERT_EQ(run("simulate " + dir.string() + " --frames 12 --seed " + std::to_string(70 + k) + " " + sets[k], d.path)
                  .status,
              0);
    const std::string in = (dir / "images").string() + " --camera " + (dir / "camera.yaml").string();
    outputs.push_back(run("detect " + in + " -q --min-confidence 0.5 --out -", d.path).out);
    if (sets[k].find("--flight") != std::string::npos)
      outputs.push_back(
          run("detect " + in + " -q --fps 30 --filter kalman --imu " + (dir / "imu.csv").string() + " --out -", d.path)
              .out);
  }
  int checked = 0;
  for (const std::string& out : outputs) {
    const auto rows = parse_csv(out);
    ASSERT_GE(rows.size(), 13u);
    for (size_t i = 1; i < rows.size(); ++i)
      for (size_t c = 2; c < rows[0].size() && c < rows[i].size(); ++c) {
        const std::string& name = rows[0][c];
        const std::string& v = rows[i][c];
        if (v.empty() || name == "file" || name == "reason" || name == "reason_code" || name == "error" ||
            name == "warning")
          continue;
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        ASSERT_TRUE(end && *end == '\0' && std::isfinite(x)) << name << " = '" << v << "' in row " << i;
        if (name.find("roll") != std::string::npos) { EXPECT_TRUE(x > -180 && x <= 180) << name << " = " << x; }
        if (name.find("pitch") != std::string::npos) { EXPECT_TRUE(x >= -90 && x <= 90) << name << " = " << x; }
        ++checked;
      }
  }
  EXPECT_GT(checked, 500);
}

// The contract every TempDir holds its tables to at its end (test_util.hpp) catches what it
// should, and passes what it should.
TEST(Cli, TheOutputContractCheckFailsOnNanAndOutOfRangeAngles) {
  test::TempDir d("contract");
  const auto write = [&](const char* name, const char* text) {
    std::ofstream(d.path / name) << text;
    return (d.path / name).string();
  };
  EXPECT_NONFATAL_FAILURE(test::expect_sane_csv(write("bad_nan.csv", "frame,roll_deg\n0,nan\n")), "roll_deg = nan");
  EXPECT_NONFATAL_FAILURE(test::expect_sane_csv(write("bad_pitch.csv", "frame,pitch_raw_deg\n0,90.5\n")),
                          "pitch_raw_deg = 90.5");
  EXPECT_NONFATAL_FAILURE(test::expect_sane_csv(write("bad_roll.csv", "frame,roll_deg\n0,-180\n")), "roll_deg = -180");
  EXPECT_NONFATAL_FAILURE(test::expect_sane_csv(write("bad_wide.csv", "frame,roll_deg\n0,1,2\n")), "wider");
  EXPECT_EQ(test::expect_sane_csv(write("good.csv", "file,frame,roll_deg,pitch_deg,reason\na.png,0,180,-90,\n")), 3);
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 3", d.path).status, 0);
  // The renderer's tables (label.csv, truth.csv) are checked with the rest.
  EXPECT_GT(test::expect_sane_outputs(d.path), 20);
}

// A 1×1 image has no haze to measure: enhance writes it with neutral figures, no crash.
TEST(Cli, EnhanceOnAOnePixelImage) {
  test::TempDir d("tiny");
  cv::imwrite((d.path / "one.png").string(), cv::Mat(1, 1, CV_8UC3, cv::Scalar(200, 150, 100)));
  const Result r = run("enhance " + (d.path / "one.png").string() + " --out " + (d.path / "out").string(), d.path);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(d.path / "out" / "one.png"));
}

TEST(Cli, OverlayVideoHasEveryFrame) {
  test::TempDir d("ovvideo");
  ASSERT_EQ(run("simulate " + (d.path / "sim").string() + " --frames 5", d.path).status, 0);
  const auto video = d.path / "overlay.avi";
  const Result r = run("detect " + (d.path / "sim" / "images").string() + " --fps 10 --overlay " + video.string() +
                           " -q --out " + (d.path / "rows.csv").string(),
                       d.path);
  ASSERT_EQ(r.status, 0) << r.err;
  cv::VideoCapture cap(video.string());
  ASSERT_TRUE(cap.isOpened());
  int frames = 0;
  for (cv::Mat f; cap.read(f); ++frames) EXPECT_EQ(f.size(), cv::Size(480, 300));
  EXPECT_EQ(frames, 5);
}

// compare writes a plot only when asked, with its three panels at the documented size.
TEST(Cli, ComparePlotsOnlyWhenAsked) {
  test::TempDir d("compare");
  const std::string flt = (d.path / "flt").string();
  ASSERT_EQ(run("simulate " + flt + " --flight --frames 12", d.path).status, 0);
  ASSERT_EQ(
      run("detect " + flt + "/images --fps 30 --camera " + flt + "/camera.yaml -q --out " + flt + "/raw.csv", d.path)
          .status,
      0);
  const std::string cmd = "cd " + d.path.string() + " && " + std::string(HORIZON_CLI) + " compare " + flt +
                          "/raw.csv " + flt + "/truth.csv --fps 30 > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_FALSE(std::filesystem::exists(d.path / "compare.png")) << "no file unless --plot";
  const auto png = d.path / "plot.png";
  ASSERT_EQ(run("compare " + flt + "/raw.csv " + flt + "/truth.csv --fps 30 --plot " + png.string(), d.path).status, 0);
  const cv::Mat img = cv::imread(png.string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.size(), cv::Size(1400, 1050));
}
