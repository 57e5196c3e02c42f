// Integration over ../shared/data/horizon-uav-dev (skips where the folder is absent).
#include "horizon/eval.hpp"
#include "test_util.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

using namespace horizon;

TEST(Dataset, HorizonUavDevDefaultMethod) {
  const auto root = test::shared_dir() / "data" / "horizon-uav-dev";
  if (!std::filesystem::exists(root / "label.csv"))
    GTEST_SKIP() << "dataset not found at " << root << " (set HORIZON_SHARED to the shared/ folder)";
  EvalOptions o;
  o.dataset = root.string();
  const auto frames = evaluate_dataset(o);
  ASSERT_EQ(frames.size(), 342u);
  const EvalSummary s = summarise(frames);
  EXPECT_EQ(s.decode_errors, 0);
  EXPECT_GE(s.pass_rate, 0.98);
  EXPECT_LE(s.mean_angle_deg, 0.6);
  EXPECT_GE(s.hlw_auc, 0.93);
  EXPECT_GE(s.mean_iou, 0.9);
}

// Hazy dev frames whose sky is brightest well above the horizon: a ridge with a uniform band
// under it, as the fogged ground's is from high up. The first pass seeks the ridge there too, but
// weighs its fit against the line's (refine/haze_horizon.hpp), and the step at the horizon keeps
// each line where it was found. Taking the ridge unweighed lifted b4…_10 into the sky at the
// default processing size, and all three at full resolution (at the default size e5…_10 fails
// either way, its line about 30 px under the horizon in the hazy ground).
TEST(Dataset, ABrightSkyAboveAHazyHorizonKeepsTheLine) {
  const auto root = test::shared_dir() / "data" / "horizon-uav-dev";
  if (!std::filesystem::exists(root / "label.csv"))
    GTEST_SKIP() << "dataset not found at " << root << " (set HORIZON_SHARED to the shared/ folder)";
  const std::string b4 = "b4-converted.mp4-00.07.44.544-00.08.07.367_10.jpg",
                    d5 = "d5-converted.mp4-00.04.00.521-00.07.04.857_10.jpg",
                    e5 = "e5-converted.mp4-00.03.59.817-00.06.58.241_10.jpg";
  const std::pair<int, std::vector<std::string>> runs[] = {{0, {b4, d5}}, {-1, {b4, d5, e5}}};
  for (const auto& [side, names] : runs) {  // the default processing size, and full resolution
    EvalOptions o;
    o.dataset = root.string();
    o.pipeline.detector.process_max_side = side;
    size_t found = 0;
    for (const FrameEval& f : evaluate_dataset(o)) {
      if (std::find(names.begin(), names.end(), f.filename) == names.end()) continue;
      ++found;
      EXPECT_TRUE(f.has_line && f.line_err.pass) << f.filename << " at process_max_side " << side;
    }
    EXPECT_EQ(found, names.size());
  }
}
