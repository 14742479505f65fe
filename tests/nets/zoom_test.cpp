// The zoomed second pass (graspkit/nets/zoom.h): the window's placement, how the two passes'
// grasps combine, and the detector around a stub that records what it is shown.
#include "graspkit/nets/zoom.h"

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "error_of.h"
#include "stub_detector.h"

namespace graspkit::nets {
namespace {

using test::ErrorOf;

TEST(ZoomWindow, CentredOnThePointAndMovedInside) {
  EXPECT_EQ(ZoomWindow(320, 240, {640, 480}, 224), cv::Rect(208, 128, 224, 224));
  EXPECT_EQ(ZoomWindow(10, 470, {640, 480}, 224), cv::Rect(0, 256, 224, 224));   // moved inside
  EXPECT_EQ(ZoomWindow(630, 5, {640, 480}, 224), cv::Rect(416, 0, 224, 224));
  EXPECT_EQ(ZoomWindow(50, 50, {100, 300}, 224), cv::Rect(0, 0, 100, 224));      // clipped to a narrow image
  EXPECT_EQ(ZoomWindow(std::nan(""), 1e300, {640, 480}, 224), cv::Rect(208, 256, 224, 224));  // NaN: the centre
}

TEST(ZoomCombine, ReplacePutsTheWindowFirstAndDropsRepeats) {
  const Grasp a{100, 100, 40, 20, 0.0, 0.9}, a_again{101, 100, 40, 20, 0.0, 0.5}, b{300, 200, 30, 15, 0.5, 0.8};
  const std::vector<Grasp> out = CombineZoomedGrasps({a, b}, {a_again}, ZoomMode::kReplace, 0);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].x, 101);  // the window's, though its score is lower
  EXPECT_EQ(out[1].x, 300);  // the whole image's `a` repeats it and is gone
  EXPECT_LT(out[1].score, 0.5 * out[0].score);  // and b scores below the window's: choosers agree
  EXPECT_EQ(CombineZoomedGrasps({a, b}, {a_again}, ZoomMode::kReplace, 1).size(), 1u);
  // Pool: found by both passes, the grasp keeps (the mean of) its scores; b, by one, half its own.
  const std::vector<Grasp> pooled = CombineZoomedGrasps({a, b}, {a_again}, ZoomMode::kPool, 0);
  ASSERT_EQ(pooled.size(), 2u);
  EXPECT_NEAR(pooled[0].score, 0.7, 1e-9);
  EXPECT_NEAR(pooled[1].score, 0.4, 1e-9);
  EXPECT_THROW(CombineZoomedGrasps({a}, {a}, ZoomMode::kNone, 0), std::invalid_argument);
}

// Records the size and the top-left pixel of every image it is shown (the test images carry their
// own coordinates in their pixels).
class RecordingStub : public test::StubDetector {
 public:
  using StubDetector::StubDetector;
  std::vector<Grasp> DetectTimed(const cv::Mat& bgr, DetectionTiming* timing) override {
    shown.push_back(bgr.size());
    corner.push_back(bgr.at<cv::Vec3b>(0, 0));
    return StubDetector::DetectTimed(bgr, timing);
  }
  std::vector<cv::Size> shown;
  std::vector<cv::Vec3b> corner;
};

// Pixel (x, y) holds (x / 4, y / 4, 0): the window's corner tells where it was cut.
cv::Mat CoordinateImage(int cols, int rows) {
  cv::Mat m(rows, cols, CV_8UC3);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(x / 4, y / 4, 0);
  }
  return m;
}

TEST(ZoomDetector, RedetectsAroundTheBestGraspAndMapsBack) {
  const Grasp best{400, 300, 40, 20, 0.1, 0.9}, other{100, 100, 40, 20, 0.1, 0.5}, in_window{50, 60, 30, 10, 0.2, 0.7};
  auto stub = std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{{640, {best, other}}, {224, {in_window}}});
  RecordingStub* seen = stub.get();
  ZoomParams p;
  p.mode = ZoomMode::kReplace;
  auto zoom = WithZoom(std::move(stub), p);
  EXPECT_NE(zoom->Describe().find("zoom replace (224 px)"), std::string::npos);
  DetectionTiming t;
  const std::vector<Grasp> out = zoom->DetectTimed(CoordinateImage(640, 480), &t);
  ASSERT_EQ(seen->shown.size(), 2u);
  EXPECT_EQ(seen->shown[1], cv::Size(224, 224));
  EXPECT_EQ(seen->corner[1], cv::Vec3b(288 / 4, 188 / 4, 0));  // the window (288, 188) around (400, 300)
  EXPECT_EQ(t.model_ms, 2.0);                                   // both passes
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].x, 288 + 50);  // the window's grasp, in the image's pixels, first
  EXPECT_EQ(out[0].y, 188 + 60);
  EXPECT_EQ(out[0].w, 30);
  EXPECT_EQ(out[1].x, 400);
}

TEST(ZoomDetector, ImagesTheWindowDoesNotMagnifyGetOnePass) {
  const Grasp g{100, 100, 40, 20, 0.1, 0.9};
  auto stub = std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{{224, {g}}, {0, {}}});
  RecordingStub* seen = stub.get();
  ZoomParams p;
  p.mode = ZoomMode::kPool;
  auto zoom = WithZoom(std::move(stub), p);
  const std::vector<Grasp> out = zoom->Detect(CoordinateImage(224, 224));  // a Cornell crop's size
  EXPECT_EQ(seen->shown.size(), 1u);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].score, 0.9);
}

TEST(ZoomDetector, NoGraspNoSecondPassAndParamsChecked) {
  auto stub = std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{{640, {}}});
  RecordingStub* seen = stub.get();
  ZoomParams p;
  p.mode = ZoomMode::kPool;
  auto zoom = WithZoom(std::move(stub), p);
  EXPECT_TRUE(zoom->Detect(CoordinateImage(640, 480)).empty());
  EXPECT_EQ(seen->shown.size(), 1u);
  EXPECT_THROW(zoom->Detect(cv::Mat()), std::invalid_argument);
  // kNone hands the detector back unchanged.
  auto plain = std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{});
  GraspDetector* raw = plain.get();
  EXPECT_EQ(WithZoom(std::move(plain), ZoomParams{}).get(), raw);
  ZoomParams bad;
  bad.mode = ZoomMode::kReplace;
  bad.window = 8;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { WithZoom(std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{}), bad); })
                .find("zoom window must be >= 32 px, got 8"),
            std::string::npos);
  bad.window = 224;
  bad.min_gain = 0.5;
  EXPECT_THROW(WithZoom(std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{}), bad), std::invalid_argument);
  EXPECT_THROW(WithZoom(nullptr, p), std::invalid_argument);
  EXPECT_EQ(ParseZoomMode("pool"), ZoomMode::kPool);
  EXPECT_NE(ErrorOf<std::invalid_argument>([] { ParseZoomMode("zoomy"); }).find("\"zoomy\""), std::string::npos);
}

}  // namespace
}  // namespace graspkit::nets
