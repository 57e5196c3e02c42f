// Integration over ../shared/data/horizon-uav-dev (skips where the folder is absent).
#include "horizon/eval.hpp"
#include "test_util.hpp"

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
