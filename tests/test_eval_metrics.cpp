// The evaluation metrics of the horizon-uav-dev README.
#include "horizon/eval.hpp"
#include "test_util.hpp"

#include <fstream>

using namespace horizon;

TEST(Metrics, IdenticalLinesHaveZeroError) {
  const cv::Size s(480, 480);
  const Line l = Line::through({0, 100}, {479, 300});
  const auto e = line_errors(l, l.flipped(), s);  // orientation does not matter
  EXPECT_NEAR(e.angle_deg, 0, 1e-9);
  EXPECT_NEAR(e.rho_px, 0, 1e-9);
  EXPECT_NEAR(e.hlw, 0, 1e-9);
  EXPECT_TRUE(e.pass);
}

TEST(Metrics, ShiftAndAngle) {
  const cv::Size s(480, 480);
  const Line a = Line::through({0, 100}, {1, 100}), b = Line::through({0, 124}, {1, 124});
  const auto e = line_errors(a, b, s);
  EXPECT_NEAR(e.rho_px, 24, 1e-9);
  EXPECT_NEAR(e.hlw, 24.0 / 480, 1e-9);
  EXPECT_FALSE(e.pass);  // |Δρ|/H = 5 % is not < 5 %
  // Angle error wraps: 89° and −89° lines are 2° apart.
  const Line c = Line::from_angle_point(89 * CV_PI / 180, {240, 240});
  const Line d = Line::from_angle_point(-89 * CV_PI / 180, {240, 240});
  EXPECT_NEAR(line_errors(c, d, s).angle_deg, 2, 1e-9);
}

TEST(Metrics, HesseRhoUsesNonNegativeNy) {
  const Line l = Line::through({0, 10}, {1, 10});  // y = 10
  EXPECT_NEAR(hesse_rho(l), 10, 1e-12);
  EXPECT_NEAR(hesse_rho(l.flipped()), 10, 1e-12);
}

TEST(Metrics, HlwAuc) {
  EXPECT_NEAR(hlw_auc({0, 0, 0}), 1.0, 1e-12);
  EXPECT_NEAR(hlw_auc({1, 1}), 0.0, 1e-12);
  EXPECT_NEAR(hlw_auc({0.125}), 0.5, 1e-12);
  EXPECT_NEAR(hlw_auc({0, std::numeric_limits<double>::infinity()}), 0.5, 1e-12);
}

TEST(Metrics, MaskIou) {
  cv::Mat a(10, 10, CV_8U, cv::Scalar(0)), b = a.clone();
  a(cv::Rect(0, 0, 10, 5)).setTo(255);
  b(cv::Rect(0, 0, 10, 4)).setTo(255);
  EXPECT_NEAR(mask_iou(a, b), 40.0 / 50.0, 1e-12);
}

TEST(Metrics, ReadLabelsBothLayouts) {
  test::TempDir d("labels");
  std::ofstream(d.path / "a.csv") << "filename,slope,offset\nx.jpg,0.5,0.25\n";
  std::ofstream(d.path / "b.csv") << "filename,has_horizon,slope,offset\nx.png,1,-0.1,0.5\ny.png,0,,\n";
  const auto a = read_labels((d.path / "a.csv").string());
  ASSERT_EQ(a.size(), 1u);
  EXPECT_TRUE(a[0].has_horizon);
  const Line la = a[0].line({480, 480});
  EXPECT_NEAR(la.signed_distance({0, 120}), 0, 1e-9);  // y = 0.5·x + 0.25·480
  EXPECT_NEAR(la.signed_distance({100, 170}), 0, 1e-9);
  const auto b = read_labels((d.path / "b.csv").string());
  ASSERT_EQ(b.size(), 2u);
  EXPECT_FALSE(b[1].has_horizon);
  std::ofstream(d.path / "c.csv") << "name,angle\n";
  EXPECT_THROW(read_labels((d.path / "c.csv").string()), Error);
}

TEST(Metrics, Percentiles) {
  EXPECT_DOUBLE_EQ(median_of({3, 1, 2}), 2);
  EXPECT_DOUBLE_EQ(percentile_of({0, 10}, 0.9), 9);
  EXPECT_TRUE(std::isnan(median_of({})));
}

TEST(Metrics, ReliabilityBinsAndRiskCoverage) {
  // Five frames with a line: the two least confident fail (one of them has no true horizon);
  // one frame has no line and does not count.
  auto frame = [](double conf, bool truth, bool pass, bool predicted = true) {
    FrameEval f;
    f.truth_has = truth;
    f.predicted_has = f.has_line = predicted;
    f.confidence = conf;
    f.line_err.pass = pass;
    if (predicted) f.err = f.line_err;
    return f;
  };
  const std::vector<FrameEval> frames{frame(0.95, true, true),   frame(0.72, true, true),
                                      frame(0.55, true, true),   frame(0.15, true, false),
                                      frame(0.05, false, false), frame(0.9, true, false, false)};
  const Reliability r = reliability(frames);
  ASSERT_EQ(r.bins.size(), 10u);
  EXPECT_EQ(r.bins[9].frames, 1);
  EXPECT_EQ(r.bins[9].passed, 1);
  EXPECT_EQ(r.bins[1].frames, 1);
  EXPECT_EQ(r.bins[1].passed, 0);
  EXPECT_EQ(r.bins[0].frames, 1);  // a line where there is no horizon never passes
  EXPECT_EQ(r.bins[0].passed, 0);
  ASSERT_EQ(r.risk_coverage.size(), 5u);
  EXPECT_DOUBLE_EQ(r.risk_coverage[2].first, 0.6);
  EXPECT_DOUBLE_EQ(r.risk_coverage[2].second, 0.0);  // the three most confident all pass
  EXPECT_DOUBLE_EQ(r.risk_coverage[4].second, 0.4);
  EXPECT_NEAR(r.aurc, (0 + 0 + 0 + 0.25 + 0.4) / 5, 1e-12);
  // Failures at the top of the confidence are what a worse AURC says.
  const Reliability worse = reliability({frame(0.95, true, false), frame(0.72, true, true), frame(0.55, true, true)});
  EXPECT_GT(worse.aurc, reliability({frame(0.95, true, true), frame(0.72, true, true), frame(0.55, true, false)}).aurc);
  // A candidate under min_confidence is a line with a confidence: it counts.
  FrameEval candidate = frame(0.25, true, true, false);
  candidate.has_line = true;
  const Reliability with_candidate = reliability({frame(0.95, true, true), candidate});
  EXPECT_EQ(with_candidate.bins[2].frames, 1);
  EXPECT_EQ(with_candidate.bins[2].passed, 1);
  EXPECT_EQ(with_candidate.risk_coverage.size(), 2u);
}
