// The zoomed second pass (graspkit/nets/zoom.h): the window's placement, how the two passes'
// grasps combine, and the detector around a stub that records what it is shown.
#include "graspkit/nets/zoom.h"

#include <gtest/gtest.h>

#include <cmath>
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

TEST(ZoomWindowSide, FollowsTheObjectNearestTheBestGrasp) {
  ZoomParams p;
  p.mode = ZoomMode::kPool;
  const cv::Size canvas(320, 240);
  const Grasp best{300, 200, 30, 10, 0, 0.9};
  // No boxes: the crops' scale, 224 px on a 240 px canvas.
  EXPECT_EQ(ZoomWindowSide(best, {}, canvas, p), 224);
  // The box nearest the grasp sets the side (2.1 x its long side), not the higher-scored one.
  const RotatedBox near{310, 190, 60, 150, 0.3, 0.2}, far{50, 50, 400, 20, 0, 0.9};
  EXPECT_EQ(ZoomWindowSide(best, {far, near}, canvas, p), 315);
  // Twice the image, twice the box: twice the window (the rule does not depend on the image's size).
  const RotatedBox twice{620, 380, 120, 300, 0.3, 0.2};
  EXPECT_EQ(ZoomWindowSide(Grasp{600, 400, 60, 20, 0, 0.9}, {twice}, canvas, p), 630);
  // A small object is not magnified past the crops' scale; non-finite boxes are skipped.
  EXPECT_EQ(ZoomWindowSide(best, {RotatedBox{300, 200, 10, 10, 0, 0.5}}, canvas, p), 224);
  EXPECT_EQ(ZoomWindowSide(best, {RotatedBox{std::nan(""), 200, 500, 500, 0, 0.5}}, canvas, p), 224);
  EXPECT_GT(ZoomWindowSide(best, {RotatedBox{300, 200, 1e300, 1, 0, 0.5}}, canvas, p), 0);  // no overflow
  EXPECT_EQ(ZoomName(p), "pool-obj2.1");
  p.min_gain = 2;
  EXPECT_EQ(ZoomName(p), "pool-obj2.1-g2");
  EXPECT_EQ(ZoomName(ZoomParams{}), "none");
}

TEST(ZoomCombine, PoolsTheTwoPassesByAgreement) {
  const Grasp a{100, 100, 40, 20, 0.0, 0.9}, a_again{101, 100, 40, 20, 0.0, 0.5}, b{300, 200, 30, 15, 0.5, 0.8};
  // Found by both passes, the grasp keeps (the mean of) its scores; b, by one, half its own.
  const std::vector<Grasp> pooled = CombineZoomedGrasps({a, b}, {a_again}, 0);
  ASSERT_EQ(pooled.size(), 2u);
  EXPECT_NEAR(pooled[0].score, 0.7, 1e-9);
  EXPECT_NEAR(pooled[1].score, 0.4, 1e-9);
  EXPECT_EQ(CombineZoomedGrasps({a, b}, {a_again}, 1).size(), 1u);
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
  // No object boxes (the stub has no R-CenterNet head): the crops' scale, a 224 px window.
  const Grasp best{400, 300, 40, 20, 0.1, 0.9}, other{100, 100, 40, 20, 0.1, 0.5}, in_window{50, 60, 30, 10, 0.2, 0.7};
  auto stub = std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{{640, {best, other}}, {224, {in_window}}});
  RecordingStub* seen = stub.get();
  ZoomParams p;
  p.mode = ZoomMode::kPool;
  auto zoom = WithZoom(std::move(stub), p);
  EXPECT_NE(zoom->Describe().find("zoom pool-obj2.1"), std::string::npos);
  DetectionTiming t;
  const std::vector<Grasp> out = zoom->DetectTimed(CoordinateImage(640, 480), &t);
  ASSERT_EQ(seen->shown.size(), 2u);
  EXPECT_EQ(seen->shown[1], cv::Size(224, 224));
  EXPECT_EQ(seen->corner[1], cv::Vec3b(288 / 4, 188 / 4, 0));  // the window (288, 188) around (400, 300)
  EXPECT_EQ(t.model_ms, 2.0);                                   // both passes
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].x, 400);  // each found by one pass: half their own scores, ranked by them
  EXPECT_NEAR(out[1].x, 288 + 50, 1e-9);  // the window's grasp, in the image's pixels
  EXPECT_NEAR(out[1].y, 188 + 60, 1e-9);
  EXPECT_NEAR(out[1].w, 30, 1e-9);
}

// A stub with object boxes: the first pass (the whole image) gives one box around its grasp.
class BoxStub : public RecordingStub {
 public:
  BoxStub(std::map<int, std::vector<Grasp>> by_width, RotatedBox box) : RecordingStub(std::move(by_width)), box_(box) {}
  DetectionOutput DetectAll(const cv::Mat& bgr, DetectionTiming* timing) override {
    DetectionOutput out;
    out.grasps = DetectTimed(bgr, timing);
    if (shown.size() == 1) out.object_boxes = {box_};
    return out;
  }
  bool HasObjectBoxes() const override { return true; }

 private:
  RotatedBox box_;
};

TEST(ZoomDetector, LargeObjectsGetOnePassSmallOnesAWindowOfTheirScale) {
  // A 1024 x 1024 image with a 450 px object: the window (945 px) would magnify by 1.08 < 1.5,
  // so the zoom stays off. The same image with a 110 px object: a 231 px window, second pass.
  ZoomParams p;
  p.mode = ZoomMode::kPool;
  const Grasp g{500, 500, 60, 20, 0.1, 0.9};
  auto large = std::make_unique<BoxStub>(std::map<int, std::vector<Grasp>>{{1024, {g}}}, RotatedBox{500, 500, 450, 200, 0, 0.8});
  BoxStub* seen = large.get();
  auto zoom = WithZoom(std::move(large), p);
  EXPECT_EQ(zoom->Detect(CoordinateImage(1024, 1024)).front().score, 0.9);
  EXPECT_EQ(seen->shown.size(), 1u);
  auto small = std::make_unique<BoxStub>(std::map<int, std::vector<Grasp>>{{1024, {g}}, {231, {}}}, RotatedBox{500, 500, 110, 50, 0, 0.8});
  BoxStub* seen2 = small.get();
  auto zoom2 = WithZoom(std::move(small), p);
  zoom2->Detect(CoordinateImage(1024, 1024));
  ASSERT_EQ(seen2->shown.size(), 2u);
  EXPECT_EQ(seen2->shown[1], cv::Size(231, 231));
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
  bad.mode = ZoomMode::kPool;
  bad.window_per_object = 0;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { WithZoom(std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{}), bad); })
                .find("zoom window_per_object must be > 0, got 0"),
            std::string::npos);
  bad.window_per_object = 2.1;
  bad.max_magnification = std::nan("");
  EXPECT_THROW(WithZoom(std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{}), bad), std::invalid_argument);
  bad.max_magnification = 1;
  bad.min_gain = 0.5;
  EXPECT_THROW(WithZoom(std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{}), bad), std::invalid_argument);
  EXPECT_THROW(WithZoom(nullptr, p), std::invalid_argument);
  EXPECT_EQ(ParseZoomMode("pool"), ZoomMode::kPool);
  EXPECT_NE(ErrorOf<std::invalid_argument>([] { ParseZoomMode("zoomy"); }).find("\"zoomy\""), std::string::npos);
  EXPECT_THROW(ParseZoomMode("replace"), std::invalid_argument);  // removed (docs/experiments/not-kept.md)
}

}  // namespace
}  // namespace graspkit::nets
