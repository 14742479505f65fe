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

TEST(ZoomWindowSide, FollowsTheFirstPassOpenings) {
  ZoomParams p;
  p.mode = ZoomMode::kPool;
  // The median opening of the top five (the sixth is not counted): 7.1 x 32 = 227 px.
  const std::vector<Grasp> first{{0, 0, 30, 10, 0, 0.9}, {0, 0, 32, 10, 0, 0.8}, {0, 0, 60, 10, 0, 0.7},
                                 {0, 0, 20, 10, 0, 0.6}, {0, 0, 34, 10, 0, 0.5}, {0, 0, 500, 10, 0, 0.4}};
  EXPECT_EQ(ZoomWindowSide(first, p), 227);
  // Twice the image, twice the openings: twice the window (the rule does not depend on the scale).
  std::vector<Grasp> twice = first;
  for (Grasp& g : twice) g.w *= 2;
  EXPECT_EQ(ZoomWindowSide(twice, p), 454);
  // Tiny openings get the smallest window; unusable ones are skipped; none usable: no window.
  EXPECT_EQ(ZoomWindowSide({{0, 0, 2, 1, 0, 0.9}}, p), 64);
  EXPECT_EQ(ZoomWindowSide({{0, 0, std::nan(""), 1, 0, 0.9}, {0, 0, 0, 1, 0, 0.8}, {0, 0, 40, 1, 0, 0.7}}, p), 284);
  EXPECT_EQ(ZoomWindowSide({{0, 0, std::nan(""), 1, 0, 0.9}}, p), 0);
  EXPECT_EQ(ZoomWindowSide({}, p), 0);
  EXPECT_GT(ZoomWindowSide({{0, 0, 1e300, 1, 0, 0.9}}, p), 0);  // no overflow
  EXPECT_EQ(ZoomName(p), "pool-x7.1");
  p.min_gain = 2;
  EXPECT_EQ(ZoomName(p), "pool-x7.1-g2");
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
  // Openings of 32 px, as on a Cornell frame: a window of 227 px.
  const Grasp best{400, 300, 32, 20, 0.1, 0.9}, other{100, 100, 32, 20, 0.1, 0.5}, in_window{50, 60, 30, 10, 0.2, 0.7};
  auto stub = std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{{640, {best, other}}, {227, {in_window}}});
  RecordingStub* seen = stub.get();
  ZoomParams p;
  p.mode = ZoomMode::kPool;
  auto zoom = WithZoom(std::move(stub), p);
  EXPECT_NE(zoom->Describe().find("zoom pool-x7.1"), std::string::npos);
  DetectionTiming t;
  const std::vector<Grasp> out = zoom->DetectTimed(CoordinateImage(640, 480), &t);
  ASSERT_EQ(seen->shown.size(), 2u);
  EXPECT_EQ(seen->shown[1], cv::Size(227, 227));
  EXPECT_EQ(seen->corner[1], cv::Vec3b(287 / 4, 187 / 4, 0));  // the window (287, 187) around (400, 300)
  EXPECT_EQ(t.model_ms, 2.0);                                   // both passes
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].x, 400);  // found by one pass each: their own scores halved, order by score
  EXPECT_NEAR(out[1].x, 287 + 50, 1e-9);  // the window's grasp, in the image's pixels
  EXPECT_NEAR(out[1].y, 187 + 60, 1e-9);
  EXPECT_NEAR(out[1].w, 30, 1e-9);
}

TEST(ZoomDetector, LargeObjectsOnALargeImageGetOnePass) {
  // A 1024 x 1024 image whose openings are 100 px: the window (710 px) would magnify by 1.44 < 1.5,
  // so the objects are already near the crops' scale and the zoom stays off. With 32 px openings
  // on the same image the window is 227 px and the second pass runs.
  const Grasp large{500, 500, 100, 30, 0.1, 0.9}, small{500, 500, 32, 20, 0.1, 0.9};
  auto stub = std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{{1024, {large}}});
  RecordingStub* seen = stub.get();
  ZoomParams p;
  p.mode = ZoomMode::kPool;
  auto zoom = WithZoom(std::move(stub), p);
  EXPECT_EQ(zoom->Detect(CoordinateImage(1024, 1024)).front().score, 0.9);
  EXPECT_EQ(seen->shown.size(), 1u);
  auto stub2 = std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{{1024, {small}}, {227, {}}});
  RecordingStub* seen2 = stub2.get();
  auto zoom2 = WithZoom(std::move(stub2), p);
  zoom2->Detect(CoordinateImage(1024, 1024));
  ASSERT_EQ(seen2->shown.size(), 2u);
  EXPECT_EQ(seen2->shown[1], cv::Size(227, 227));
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
  bad.min_window = 8;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { WithZoom(std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{}), bad); })
                .find("zoom min_window must be >= 32 px, got 8"),
            std::string::npos);
  bad.min_window = 64;
  bad.window_per_opening = std::nan("");
  EXPECT_THROW(WithZoom(std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{}), bad), std::invalid_argument);
  bad.window_per_opening = 7.1;
  bad.scale_grasps = 0;
  EXPECT_THROW(WithZoom(std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{}), bad), std::invalid_argument);
  bad.scale_grasps = 5;
  bad.min_gain = 0.5;
  EXPECT_THROW(WithZoom(std::make_unique<RecordingStub>(std::map<int, std::vector<Grasp>>{}), bad), std::invalid_argument);
  EXPECT_THROW(WithZoom(nullptr, p), std::invalid_argument);
  EXPECT_EQ(ParseZoomMode("pool"), ZoomMode::kPool);
  EXPECT_NE(ErrorOf<std::invalid_argument>([] { ParseZoomMode("zoomy"); }).find("\"zoomy\""), std::string::npos);
  EXPECT_THROW(ParseZoomMode("replace"), std::invalid_argument);  // removed (docs/experiments/not-kept.md)
}

}  // namespace
}  // namespace graspkit::nets
