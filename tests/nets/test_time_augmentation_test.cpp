// Test-time augmentation (graspkit/nets/test_time_augmentation.h): mirrored grasps, the pooling of
// the views' candidates, and the augmented detector around a stub that records what it is shown.
#include "graspkit/nets/test_time_augmentation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "error_of.h"
#include "graspkit/core/angles.h"
#include "graspkit/nets/inference_detector.h"

namespace graspkit::nets {
namespace {

using test::ErrorOf;

void ExpectSameGrasp(const Grasp& a, const Grasp& b, double tol = 1e-9) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.w, b.w, tol);
  EXPECT_NEAR(a.h, b.h, tol);
  EXPECT_NEAR(GraspAngleDistance(a.theta, b.theta), 0.0, tol) << a.theta << " vs " << b.theta;
  EXPECT_EQ(a.score, b.score);
}

// --- MirrorGrasp ---

constexpr int kCols = 100, kRows = 60;

TEST(TtaMirror, LeftRightMapsXAndNegatesTheta) {
  const Grasp g{10, 20, 40, 15, 0.3, 0.7};
  const Grasp m = MirrorGrasp(g, true, false, kCols, kRows);
  EXPECT_EQ(m.x, kCols - 1 - 10);
  EXPECT_EQ(m.y, 20);
  EXPECT_EQ(m.w, 40);
  EXPECT_EQ(m.h, 15);
  EXPECT_DOUBLE_EQ(m.theta, -0.3);
  EXPECT_EQ(m.score, 0.7);
}

TEST(TtaMirror, UpDownMapsYAndNegatesTheta) {
  const Grasp m = MirrorGrasp({10, 20, 40, 15, 0.3, 0.7}, false, true, kCols, kRows);
  EXPECT_EQ(m.x, 10);
  EXPECT_EQ(m.y, kRows - 1 - 20);
  EXPECT_DOUBLE_EQ(m.theta, -0.3);
}

TEST(TtaMirror, BothMirrorsKeepTheta) {
  const Grasp m = MirrorGrasp({10, 20, 40, 15, 0.3, 0.7}, true, true, kCols, kRows);
  EXPECT_EQ(m.x, kCols - 1 - 10);
  EXPECT_EQ(m.y, kRows - 1 - 20);
  EXPECT_DOUBLE_EQ(m.theta, 0.3);
}

TEST(TtaMirror, NegatedThetaIsWrappedIntoHalfOpenRange) {
  for (const bool up_down : {false, true}) {
    const Grasp m = MirrorGrasp({10, 20, 40, 15, -kPi / 2, 0.7}, !up_down, up_down, kCols, kRows);
    EXPECT_GE(m.theta, -kPi / 2);
    EXPECT_LT(m.theta, kPi / 2);
    EXPECT_DOUBLE_EQ(m.theta, WrapHalfPi(kPi / 2));
  }
}

TEST(TtaMirror, MirroringTwiceGivesTheGraspBack) {
  for (const double theta : {-kPi / 2, -1.0, 0.0, 0.3, 1.4}) {
    const Grasp g{12.5, 33.25, 40, 15, theta, 0.6};
    for (const auto& [lr, ud] : {std::pair{true, false}, std::pair{false, true}, std::pair{true, true}}) {
      SCOPED_TRACE(testing::Message() << "theta " << theta << " lr " << lr << " ud " << ud);
      const Grasp back = MirrorGrasp(MirrorGrasp(g, lr, ud, kCols, kRows), lr, ud, kCols, kRows);
      ExpectSameGrasp(back, g, 1e-12);
    }
  }
}

TEST(TtaMirror, CornersAreTheMirroredCorners) {
  const Grasp g{30, 20, 40, 16, DegToRad(25), 0.5};
  for (const auto& [lr, ud] : {std::pair{true, false}, std::pair{false, true}, std::pair{true, true}}) {
    SCOPED_TRACE(testing::Message() << "lr " << lr << " ud " << ud);
    const Corners mirrored = MirrorGrasp(g, lr, ud, kCols, kRows).ToCorners();
    for (const Eigen::Vector2d& c : g.ToCorners()) {
      const Eigen::Vector2d want(lr ? kCols - 1 - c.x() : c.x(), ud ? kRows - 1 - c.y() : c.y());
      double nearest = 1e9;
      for (const Eigen::Vector2d& m : mirrored) nearest = std::min(nearest, (m - want).norm());
      EXPECT_LT(nearest, 1e-9);
    }
  }
}

// --- PoolAugmentedGrasps ---

TEST(TtaPool, AGraspInEveryViewKeepsTheMeanOfItsMatchesAndAppearsOnce) {
  const Grasp a{100, 50, 40, 20, 0.0, 0.8};
  const Grasp b{102, 50, 40, 20, 0.0, 0.6};
  const std::vector<Grasp> pooled = PoolAugmentedGrasps({{a}, {b}}, 0);
  ASSERT_EQ(pooled.size(), 1u);
  EXPECT_NEAR(pooled[0].score, 0.7, 1e-12);
  EXPECT_NEAR(pooled[0].x, (0.8 * 100 + 0.6 * 102) / 1.4, 1e-9);
  EXPECT_NEAR(pooled[0].y, 50, 1e-9);
  // The same grasp in all views keeps its score exactly.
  const std::vector<Grasp> same = PoolAugmentedGrasps({{a}, {a}, {a}, {a}}, 0);
  ASSERT_EQ(same.size(), 1u);
  EXPECT_NEAR(same[0].score, 0.8, 1e-12);
}

TEST(TtaPool, AGraspInOneOfTwoViewsGetsHalfItsScore) {
  const Grasp lone{40, 50, 40, 20, 0.0, 0.9};
  const Grasp agreed{150, 50, 40, 20, DegToRad(30), 0.6};
  const std::vector<Grasp> pooled = PoolAugmentedGrasps({{lone, agreed}, {agreed}}, 0);
  ASSERT_EQ(pooled.size(), 2u);
  EXPECT_NEAR(pooled[0].x, agreed.x, 1e-9);
  EXPECT_NEAR(pooled[0].score, 0.6, 1e-12);
  EXPECT_NEAR(pooled[1].x, lone.x, 1e-9);
  EXPECT_NEAR(pooled[1].score, 0.45, 1e-12);
}

TEST(TtaPool, AnglesAreAveragedAcrossTheWrap) {
  const Grasp a{100, 50, 40, 20, DegToRad(89), 0.5};
  const Grasp b{100, 50, 40, 20, DegToRad(-89), 0.5};
  const std::vector<Grasp> pooled = PoolAugmentedGrasps({{a}, {b}}, 0);
  ASSERT_EQ(pooled.size(), 1u);
  EXPECT_NEAR(RadToDeg(GraspAngleDistance(pooled[0].theta, kPi / 2)), 0.0, 1e-6) << RadToDeg(pooled[0].theta);
  EXPECT_GE(pooled[0].theta, -kPi / 2);
  EXPECT_LT(pooled[0].theta, kPi / 2);
  EXPECT_NEAR(pooled[0].score, 0.5, 1e-12);
  // Unequal scores pull the mean towards the stronger one, on the short way round.
  const Grasp c{100, 50, 40, 20, DegToRad(-85), 0.3};
  const std::vector<Grasp> pulled = PoolAugmentedGrasps({{a}, {c}}, 0);
  ASSERT_EQ(pulled.size(), 1u);
  EXPECT_LT(RadToDeg(GraspAngleDistance(pulled[0].theta, DegToRad(89))), 3.0) << RadToDeg(pulled[0].theta);
}

TEST(TtaPool, ViewsDisagreeingOnTheAngleDoNotMatch) {
  const Grasp a{100, 50, 40, 20, 0.0, 0.8};
  const Grasp b{100, 50, 40, 20, DegToRad(70), 0.6};
  const std::vector<Grasp> pooled = PoolAugmentedGrasps({{a}, {b}}, 0);
  ASSERT_EQ(pooled.size(), 2u);
  EXPECT_NEAR(pooled[0].score, 0.4, 1e-12);
  EXPECT_NEAR(pooled[1].score, 0.3, 1e-12);
}

TEST(TtaPool, MaxCountLimitsTheResult) {
  std::vector<Grasp> view;
  for (int i = 0; i < 5; ++i) view.push_back({30.0 + 60 * i, 50, 40, 20, 0.0, 0.9 - 0.1 * i});
  EXPECT_EQ(PoolAugmentedGrasps({view}, 0).size(), 5u);
  const std::vector<Grasp> two = PoolAugmentedGrasps({view, view}, 2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_NEAR(two[0].x, 30, 1e-9);
  EXPECT_NEAR(two[1].x, 90, 1e-9);
  // One view: the ranking comes back as it was.
  const std::vector<Grasp> one = PoolAugmentedGrasps({view}, 0);
  for (size_t i = 0; i < view.size(); ++i) ExpectSameGrasp(one[i], view[i]);
}

TEST(TtaPool, NonFiniteCandidatesAreDropped) {
  const Grasp bad{std::nan(""), 50, 40, 20, 0.0, 0.95};
  const Grasp good{100, 50, 40, 20, 0.0, 0.8};
  const std::vector<Grasp> pooled = PoolAugmentedGrasps({{bad, good}, {good}}, 0);
  ASSERT_EQ(pooled.size(), 1u);
  EXPECT_NEAR(pooled[0].x, 100, 1e-9);
}

TEST(TtaPool, RejectsNoViewsAndBadParams) {
  EXPECT_NE(ErrorOf<std::invalid_argument>([] { PoolAugmentedGrasps({}, 0); }).find("view"),
            std::string::npos);
  EXPECT_NE(ErrorOf<std::invalid_argument>([] { PoolAugmentedGrasps({{}}, -1); }).find("max_count"),
            std::string::npos);
  EXPECT_TRUE(PoolAugmentedGrasps({{}, {}}, 0).empty());
  for (const double min_iou : {-0.1, 1.0}) {
    TtaPoolParams p;
    p.min_iou = min_iou;
    EXPECT_NE(ErrorOf<std::invalid_argument>([&] { PoolAugmentedGrasps({{}}, 0, p); }).find("min_iou"),
              std::string::npos);
  }
  for (const double max_angle : {0.0, 91.0}) {
    TtaPoolParams p;
    p.max_angle_deg = max_angle;
    EXPECT_NE(ErrorOf<std::invalid_argument>([&] { PoolAugmentedGrasps({{}}, 0, p); }).find("max_angle_deg"),
              std::string::npos);
  }
}

// --- WithTestTimeAugmentation ---

// Returns the same detection for every image and keeps a copy of each image it is shown. Its boxes
// carry the call's number in `score`, so the output says which view they came from.
class RecordingDetector : public GraspDetector {
 public:
  explicit RecordingDetector(DetectionOutput fixed) : fixed_(std::move(fixed)) {}
  std::vector<Grasp> DetectTimed(const cv::Mat& bgr, DetectionTiming* timing) override {
    return DetectAll(bgr, timing).grasps;
  }
  DetectionOutput DetectAll(const cv::Mat& bgr, DetectionTiming* timing) override {
    seen.push_back(bgr.clone());
    if (timing) *timing = {1.0, 2.0};
    DetectionOutput out = fixed_;  // the mask's pixels are shared with fixed_, as a cache would
    for (RotatedBox& b : out.object_boxes) b.score = static_cast<double>(seen.size());
    return out;
  }
  bool HasSegmentation() const override { return true; }
  std::string Describe() const override { return "stub"; }
  const ModelConfig& config() const override { return config_; }
  const DetectionOutput& fixed() const { return fixed_; }

  std::vector<cv::Mat> seen;

 private:
  DetectionOutput fixed_;
  ModelConfig config_;
};

// A kCols × kRows grey image with one blue pixel at (5, 7).
cv::Mat MarkedImage() {
  cv::Mat bgr(kRows, kCols, CV_8UC3, cv::Scalar(100, 100, 100));
  bgr.at<cv::Vec3b>(7, 5) = cv::Vec3b(255, 0, 0);
  return bgr;
}

DetectionOutput FixedDetection() {
  DetectionOutput d;
  d.grasps = {{10, 20, 30, 12, 0.3, 0.8}};
  d.object_probability = cv::Mat(kRows, kCols, CV_32FC1, cv::Scalar(0));
  d.object_probability.at<float>(3, 2) = 1.0f;
  d.object_boxes = {{10, 20, 30, 20, 0.1, 0.0}};
  return d;
}

struct Augmented {
  explicit Augmented(TtaMode mode) {
    auto stub = std::make_unique<RecordingDetector>(FixedDetection());
    inner = stub.get();
    detector = WithTestTimeAugmentation(std::move(stub), mode);
  }
  RecordingDetector* inner;
  std::unique_ptr<GraspDetector> detector;
};

bool IsBlue(const cv::Mat& bgr, int x, int y) { return bgr.at<cv::Vec3b>(y, x) == cv::Vec3b(255, 0, 0); }

TEST(TtaDetector, NoneGivesTheDetectorBack) {
  auto stub = std::make_unique<RecordingDetector>(FixedDetection());
  GraspDetector* raw = stub.get();
  const std::unique_ptr<GraspDetector> same = WithTestTimeAugmentation(std::move(stub), TtaMode::kNone);
  EXPECT_EQ(same.get(), raw);
}

TEST(TtaDetector, RejectsANullDetectorAndBadParams) {
  EXPECT_THROW(WithTestTimeAugmentation(nullptr, TtaMode::kFlips), std::invalid_argument);
  TtaPoolParams p;
  p.max_angle_deg = 0;
  EXPECT_THROW(
      WithTestTimeAugmentation(std::make_unique<RecordingDetector>(FixedDetection()), TtaMode::kFlips, p),
      std::invalid_argument);
  Augmented a(TtaMode::kFlips);
  EXPECT_THROW(a.detector->DetectAll(cv::Mat(), nullptr), std::invalid_argument);
  EXPECT_THROW(a.detector->DetectAll(cv::Mat(kRows, kCols, CV_8UC1), nullptr), std::invalid_argument);
}

TEST(TtaDetector, FlipsRunsOnAllFourMirrors) {
  Augmented a(TtaMode::kFlips);
  const cv::Mat bgr = MarkedImage();
  DetectionTiming timing;
  a.detector->DetectAll(bgr, &timing);
  ASSERT_EQ(a.inner->seen.size(), 4u);
  EXPECT_TRUE(IsBlue(a.inner->seen[0], 5, 7));
  EXPECT_TRUE(IsBlue(a.inner->seen[1], kCols - 1 - 5, 7));
  EXPECT_FALSE(IsBlue(a.inner->seen[1], 5, 7));
  EXPECT_TRUE(IsBlue(a.inner->seen[2], 5, kRows - 1 - 7));
  EXPECT_TRUE(IsBlue(a.inner->seen[3], kCols - 1 - 5, kRows - 1 - 7));
  EXPECT_DOUBLE_EQ(timing.model_ms, 4.0);
  EXPECT_DOUBLE_EQ(timing.total_ms, 8.0);
  // The caller's image is left as it was.
  EXPECT_TRUE(IsBlue(bgr, 5, 7));
  EXPECT_FALSE(IsBlue(bgr, kCols - 1 - 5, 7));
}

TEST(TtaDetector, AGraspAtTheSamePixelOfEveryViewPoolsToFourQuarterScoredGrasps) {
  // The stub finds (10, 20, θ = 0.3) in each view; in the left-right mirror that is
  // (cols − 1 − 10, 20, −0.3) of the original, and so on. None overlap, so each is found by one
  // view of four: a quarter of the score.
  Augmented a(TtaMode::kFlips);
  const std::vector<Grasp> grasps = a.detector->DetectAll(MarkedImage(), nullptr).grasps;
  ASSERT_EQ(grasps.size(), 4u);
  ExpectSameGrasp(grasps[0], {10, 20, 30, 12, 0.3, 0.2});
  const auto found = [&](const Grasp& want) {
    return std::any_of(grasps.begin(), grasps.end(), [&](const Grasp& g) {
      return std::abs(g.x - want.x) < 1e-9 && std::abs(g.y - want.y) < 1e-9 && std::abs(g.theta - want.theta) < 1e-9 &&
             std::abs(g.score - want.score) < 1e-9;
    });
  };
  EXPECT_TRUE(found({kCols - 1 - 10, 20, 30, 12, -0.3, 0.2}));
  EXPECT_TRUE(found({10, kRows - 1 - 20, 30, 12, -0.3, 0.2}));
  EXPECT_TRUE(found({kCols - 1 - 10, kRows - 1 - 20, 30, 12, 0.3, 0.2}));
  // Detect gives the same pooled grasps.
  const std::vector<Grasp> again = a.detector->Detect(MarkedImage());
  ASSERT_EQ(again.size(), 4u);
  ExpectSameGrasp(again[1], grasps[1]);
}

TEST(TtaDetector, ObjectProbabilityIsTheMeanOfTheViewsFlippedBack) {
  Augmented a(TtaMode::kFlips);
  const DetectionOutput d = a.detector->DetectAll(MarkedImage(), nullptr);
  ASSERT_EQ(d.object_probability.type(), CV_32FC1);
  ASSERT_EQ(d.object_probability.size(), cv::Size(kCols, kRows));
  // The stub's one pixel at (2, 3) is at (cols − 1 − 2, 3) of the left-right mirror's mask, and
  // so on, flipped back.
  EXPECT_FLOAT_EQ(d.object_probability.at<float>(3, 2), 0.25f);
  EXPECT_FLOAT_EQ(d.object_probability.at<float>(3, kCols - 1 - 2), 0.25f);
  EXPECT_FLOAT_EQ(d.object_probability.at<float>(kRows - 1 - 3, 2), 0.25f);
  EXPECT_DOUBLE_EQ(cv::sum(d.object_probability)[0], 1.0);
  // The stub's own mask is not flipped in place.
  EXPECT_FLOAT_EQ(a.inner->fixed().object_probability.at<float>(3, 2), 1.0f);
  EXPECT_FLOAT_EQ(a.inner->fixed().object_probability.at<float>(3, kCols - 1 - 2), 0.0f);
}

TEST(TtaDetector, ObjectBoxesComeFromTheFirstView) {
  Augmented a(TtaMode::kFlips);
  const DetectionOutput d = a.detector->DetectAll(MarkedImage(), nullptr);
  ASSERT_EQ(d.object_boxes.size(), 1u);
  EXPECT_EQ(d.object_boxes[0].score, 1.0);  // the first call's
  EXPECT_EQ(d.object_boxes[0].x, 10);
  EXPECT_EQ(d.object_boxes[0].theta, 0.1);
}

TEST(TtaDetector, DescribesTheAugmentationAndForwardsTheRest) {
  Augmented a(TtaMode::kFlips);
  const std::string text = a.detector->Describe();
  EXPECT_NE(text.find("stub"), std::string::npos) << text;
  EXPECT_NE(text.find("flips"), std::string::npos) << text;
  EXPECT_TRUE(a.detector->HasSegmentation());
  EXPECT_FALSE(a.detector->HasObjectBoxes());
  EXPECT_EQ(&a.detector->config(), &a.inner->config());
}

TEST(TtaMode, ParsesItsNamesAndRejectsOthers) {
  for (const TtaMode m : {TtaMode::kNone, TtaMode::kFlips}) EXPECT_EQ(ParseTtaMode(ToString(m)), m);
  EXPECT_EQ(ToString(TtaMode::kFlips), "flips");
  EXPECT_THROW(ParseTtaMode("flip"), std::invalid_argument);      // removed: docs/experiments/not-kept.md
  EXPECT_THROW(ParseTtaMode("dihedral"), std::invalid_argument);  // removed
  const std::string e = ErrorOf<std::invalid_argument>([] { ParseTtaMode("flipz"); });
  EXPECT_NE(e.find("flipz"), std::string::npos) << e;
  EXPECT_THROW(ParseTtaMode(""), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::nets

namespace graspkit::nets {
namespace {

// --accurate: the mirrors pooled with the zoom, on the caller's device and threads.
TEST(AccurateInference, IsFlipsWithZoomPoolOnTheGivenDevice) {
  DetectorOptions d;
  d.threads = 3;
  const InferenceOptions o = AccurateInference(d);
  EXPECT_EQ(o.tta, TtaMode::kFlips);
  EXPECT_EQ(o.zoom.mode, ZoomMode::kPool);
  EXPECT_EQ(o.detector.threads, 3);
  EXPECT_EQ(ScoredVariantName("", o), "stage1+tta-flips+zoom-pool-obj2.1");
  EXPECT_EQ(ScoredVariantName("fused", InferenceOptions{}), "fused");
}

}  // namespace
}  // namespace graspkit::nets
