// An honest has_horizon: the calibrated confidence, min_confidence and the candidate it leaves,
// thin skies found by the cascade's second pass, and views without a horizon abstained on. All on
// rendered views with exact truth (seeds not used by the calibration or the stress table).
#include "ghld/confidence.hpp"
#include "horizon/eval.hpp"
#include "horizon/ghld.hpp"
#include "horizon/pipeline.hpp"
#include "horizon/sim.hpp"
#include "test_util.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>

using namespace horizon;
namespace fs = std::filesystem;

namespace {
// `frames` views at 480×300 (the calibration's size), evaluated with the default pipeline.
std::vector<FrameEval> rendered_eval(const fs::path& dir, Views views, uint64_t seed, int frames,
                                     const PipelineOptions* pipeline = nullptr) {
  SimOptions o;
  o.frames = frames;
  o.seed = seed;
  o.views = views;
  simulate_dataset(dir.string(), o);
  EvalOptions e;
  e.dataset = dir.string();
  if (pipeline) e.pipeline = *pipeline;
  e.pipeline.camera = CameraModel::from_yaml((dir / "camera.yaml").string());
  return evaluate_dataset(e);
}

int count(const std::vector<FrameEval>& v, bool (*pred)(const FrameEval&)) {
  return int(std::count_if(v.begin(), v.end(), pred));
}
}  // namespace

TEST(Confidence, ThinSkiesAreFoundByTheSecondPassAndTheirLinesPass) {
  test::TempDir d("thin");
  const auto tuned = rendered_eval(d.path, Views::kThinSky, 71, 30);
  const int passed = count(tuned, [](const FrameEval& f) { return f.predicted_has && f.err.pass; });
  EXPECT_GE(passed, 26) << "of 30 thin-sky views";
  // Without the second pass the size filter (Thr_size = 10 %) removes these skies.
  EXPECT_LE(ghld::GhldParams::tuned().cascade.thin_sky_fraction, 0.02);  // the 2 % of the frame
  PipelineOptions paper_cascade;
  paper_cascade.detector.preset = Preset::kPaper;
  paper_cascade.detector.min_confidence = 0;
  const auto paper = rendered_eval(d.path / "paper", Views::kThinSky, 71, 30, &paper_cascade);
  EXPECT_LT(count(paper, [](const FrameEval& f) { return f.has_line; }), 15) << "the paper's cascade, one pass";
}

TEST(Confidence, ViewsWithoutAHorizonGiveNoHorizon) {
  test::TempDir d("none");
  const auto frames = rendered_eval(d.path, Views::kNoHorizon, 72, 40);
  const int reported = count(frames, [](const FrameEval& f) { return f.predicted_has; });
  EXPECT_LE(reported, 1) << "of 40 ground-only and sky-only views";
  // A line under the threshold, one the thick-haze pass read inverted, one with sky on its
  // ground side, or one with a region like its sky beyond it.
  for (const auto& f : frames) {
    const Reason why = f.result.detection.reason_code;
    if (f.has_line && !f.predicted_has && why != Reason::kInvertedInHaze && why != Reason::kSkyBelowLine &&
        why != Reason::kSkyBeyondLine) {
      EXPECT_EQ(why, Reason::kLowConfidence) << f.filename;
      EXPECT_LT(f.confidence, ghld::GhldParams::tuned().min_confidence) << f.filename;
    }
  }
}

TEST(Confidence, ReportedLinesPassAndConfidenceRisesWithPassing) {
  test::TempDir d("mixed");
  auto frames = rendered_eval(d.path / "a", Views::kRandom, 73, 30);
  for (auto& f : rendered_eval(d.path / "b", Views::kThinSky, 74, 30)) frames.push_back(std::move(f));
  for (auto& f : rendered_eval(d.path / "c", Views::kNoHorizon, 75, 30)) frames.push_back(std::move(f));
  int reported = 0, reported_fail = 0, low = 0, low_pass = 0;
  for (const auto& f : frames) {
    if (!f.has_line) continue;
    const bool pass = f.truth_has && f.line_err.pass;
    if (f.predicted_has) {
      ++reported;
      reported_fail += !pass;
    } else {
      ++low;
      low_pass += pass;
    }
  }
  ASSERT_GT(reported, 50);
  EXPECT_LE(reported_fail, 1) << "of " << reported << " reported lines";
  if (low > 0) { EXPECT_LT(double(low_pass) / low, 1.0 - double(reported_fail) / reported); }
  const Reliability r = reliability(frames);
  ASSERT_FALSE(r.risk_coverage.empty());
  EXPECT_LT(r.aurc, 0.05);
}

TEST(Confidence, ALineUnderTheThresholdIsKeptAsACandidate) {
  const cv::Mat img = render_forward(test::test_camera(), {12, 4}, 30, {0, 0}, test::clean_scene(3)).bgr;
  DetectorOptions o;
  o.min_confidence = 0;
  const Detection all = make_detector(o)->detect(img);
  ASSERT_TRUE(all.has_horizon);
  EXPECT_FALSE(all.candidate);
  EXPECT_GT(all.confidence, 0.9);  // a clean horizon
  o.min_confidence = 1.0;
  auto strict = make_detector(o);
  const Detection c = strict->detect(img);
  EXPECT_FALSE(c.has_horizon);
  EXPECT_TRUE(c.candidate);
  EXPECT_EQ(c.reason_code, Reason::kLowConfidence);
  EXPECT_NE(c.reason.find("low confidence"), std::string::npos) << c.reason;
  EXPECT_NE(c.reason.find("< 1.00"), std::string::npos) << c.reason;
  EXPECT_DOUBLE_EQ(c.confidence, all.confidence);
  EXPECT_DOUBLE_EQ(c.line.c, all.line.c);
  // Just under a threshold, the reason still reads as under it.
  for (double above : {0.001, 0.004}) {
    strict->set_min_confidence(std::min(1.0, all.confidence + above));
    const Detection near = strict->detect(img);
    ASSERT_EQ(near.reason_code, Reason::kLowConfidence);
    double shown = 0, threshold = 0;
    ASSERT_EQ(std::sscanf(near.reason.c_str(), "low confidence %lf < %lf", &shown, &threshold), 2) << near.reason;
    EXPECT_LT(shown, threshold) << near.reason;
  }
  // The pipeline gives the candidate's attitude but no attitude to use.
  PipelineOptions po;
  po.detector.min_confidence = 1.0;
  const FrameResult r = Pipeline(po).process(img);
  EXPECT_TRUE(r.detection.candidate);
  EXPECT_FALSE(r.has_attitude);
  EXPECT_NEAR(r.attitude.roll_deg, 12, 1.0);
}

TEST(Confidence, EvidenceLowersTheConfidenceWhereItShould) {
  const auto p = ghld::GhldParams::tuned().confidence;
  LineEvidence good;
  good.residual = 0.002;
  const double base = ghld::confidence_from_evidence(good, p);
  EXPECT_GT(base, 0.9);
  for (auto weaken : {+[](LineEvidence& e) { e.support = 0.3; }, +[](LineEvidence& e) { e.sharpness = 0.0; },
                      +[](LineEvidence& e) { e.residual = 0.05; }, +[](LineEvidence& e) { e.against_prior = true; }}) {
    LineEvidence e = good;
    weaken(e);
    EXPECT_LT(ghld::confidence_from_evidence(e, p), base);
  }
  // The raw form is the product of the factors.
  ghld::ConfidenceParams raw;
  LineEvidence e;
  e.sky_score = 0.8;
  e.support = 0.5;
  EXPECT_DOUBLE_EQ(ghld::confidence_from_evidence(e, raw), 0.4);
}

TEST(Confidence, MinConfidenceOutsideZeroOneIsRefused) {
  for (double bad : {-0.1, 1.5, std::nan("")}) {
    DetectorOptions o;
    o.min_confidence = bad;
    EXPECT_THROW(make_detector(o), Error) << bad;
  }
  EXPECT_THROW(make_detector({})->set_min_confidence(2.0), Error);
}

// The pass test reads the sky's side from the labelled mask: the same lines against masks with
// sky and ground swapped are all upside down, and none passes, however close it lies.
TEST(Confidence, ALineWithItsSkyUpsideDownFailsThePassTest) {
  test::TempDir d("inverted");
  const auto upright = rendered_eval(d.path, Views::kRandom, 73, 6);
  const int passed = count(upright, [](const FrameEval& f) { return f.predicted_has && f.err.pass; });
  EXPECT_GE(passed, 5);
  EXPECT_EQ(count(upright, [](const FrameEval& f) { return f.inverted; }), 0);
  EvalOptions e;
  e.dataset = d.path.string();
  e.pipeline.camera = CameraModel::from_yaml((d.path / "camera.yaml").string());
  for (const auto& f : fs::directory_iterator(d.path / "masks" / "sky")) {
    cv::Mat m = cv::imread(f.path().string(), cv::IMREAD_GRAYSCALE);
    cv::imwrite(f.path().string(), 255 - m);
  }
  const auto swapped = evaluate_dataset(e);
  EXPECT_EQ(count(swapped, [](const FrameEval& f) { return f.inverted; }), passed);
  EXPECT_EQ(count(swapped, [](const FrameEval& f) { return f.predicted_has && f.err.pass; }), 0);
  EXPECT_EQ(summarise(swapped).inverted, count(swapped, [](const FrameEval& f) { return f.predicted_has; }));
}

// A sky seen alone under a fisheye lens, an OSD's text along its bottom: the sky mask leaves out
// only the glyphs, and a line through them has sky on its ground side too. Such a line is the
// candidate (GhldParams::min_ground_share, Reason::kSkyBelowLine); views with a horizon, thin
// skies under the same OSD among them, lose none to it.
TEST(Confidence, ALineWithSkyOnItsGroundSideIsACandidate) {
  struct Set {
    uint64_t seed;
    Views views;
    int frames;
  };
  for (const Set& s : {Set{1044, Views::kNoHorizon, 50}, Set{1057, Views::kThinSky, 40}}) {
    test::TempDir d("ground_side");
    SimOptions o;
    o.frames = s.frames;
    o.seed = o.scene.seed = s.seed;  // as `horizon simulate --seed` sets them
    o.views = s.views;
    o.osd = true;
    if (s.views == Views::kNoHorizon) {
      o.lens = Lens::kFisheye;
      o.hfov_deg = 150;
    }
    simulate_dataset(d.path.string(), o);
    EvalOptions e;
    e.dataset = d.path.string();
    e.pipeline.camera = CameraModel::from_yaml((d.path / "camera.yaml").string());
    int reported = 0, refused = 0, passing = 0;
    for (const auto& f : evaluate_dataset(e)) {
      reported += f.predicted_has;
      passing += f.predicted_has && f.err.pass;
      if (f.result.detection.reason_code != Reason::kSkyBelowLine) continue;
      ++refused;
      EXPECT_TRUE(f.result.detection.candidate && !f.result.detection.has_horizon) << f.filename;
      EXPECT_NE(f.result.detection.reason.find("splits no sky from ground"), std::string::npos)
          << f.result.detection.reason;
    }
    std::printf("seed %d: %d lines reported, %d pass, %d refused for sky on the ground side\n", int(s.seed), reported,
                passing, refused);
    if (s.views == Views::kNoHorizon) {
      EXPECT_GE(refused, 2);
      EXPECT_LE(reported, 3) << "of 50 fisheye views of the ground or the sky alone";
    } else {
      EXPECT_EQ(refused, 0);
      EXPECT_GE(passing, 36) << "of 40 thin skies under an OSD";
    }
  }
  ghld::GhldParams bad = ghld::GhldParams::tuned();
  for (double g : {-0.1, 1.0, std::nan("")}) {
    bad.min_ground_share = g;
    EXPECT_THROW(ghld::GhldDetector{bad}, Error) << g;
  }
}
