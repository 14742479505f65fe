#include "graspkit/vision/object_masks.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "error_of.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"

namespace graspkit::vision {
namespace {
using test::ErrorOf;
using ::testing::HasSubstr;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A box standing on the table: footprint centre (along the table's axes e1, e2, metres from
// the table's origin), size and yaw about the table normal.
struct TableBox {
  double s1 = 0.0, s2 = 0.0;
  Eigen::Vector3d size_m{0.12, 0.08, 0.04};  // length, width, height
  double yaw_rad = 0.0;
};

// Depth (exact ray casting) of a table plane 0.8 m in front of the camera, tilted `tilt_deg`
// about the camera's x axis, with boxes on it; `truth` gets the pixels whose ray meets a box
// (255), `which` the index + 1 of that box.
struct TableScene {
  cv::Mat depth, truth, which;
  CameraIntrinsics camera = KinectV1LikeIntrinsics();
  Eigen::Vector3d normal_C;  // towards the camera
};

TableScene RenderTable(double tilt_deg, const std::vector<TableBox>& boxes) {
  TableScene s;
  const CameraIntrinsics& K = s.camera;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(DegToRad(tilt_deg), Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d origin(0, 0, 0.8);
  const Eigen::Vector3d n = R * Eigen::Vector3d(0, 0, -1), e1 = R * Eigen::Vector3d::UnitX(),
                        e2 = n.cross(e1);
  s.normal_C = n;
  s.depth.create(K.height, K.width, CV_32FC1);
  s.truth = cv::Mat::zeros(K.height, K.width, CV_8UC1);
  s.which = cv::Mat::zeros(K.height, K.width, CV_8UC1);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d ray = Deproject(K, u, v, 1.0);
      double t = n.dot(origin) / n.dot(ray);  // the table
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        const TableBox& box = boxes[b];
        const Eigen::Vector3d a1 = std::cos(box.yaw_rad) * e1 + std::sin(box.yaw_rad) * e2;
        const Eigen::Vector3d a2 = n.cross(a1);
        const Eigen::Vector3d centre = origin + box.s1 * e1 + box.s2 * e2 + n * (box.size_m.z() / 2);
        // Slabs in the box's frame.
        double t_near = 0, t_far = std::numeric_limits<double>::infinity();
        const Eigen::Vector3d axes[3] = {a1, a2, n};
        bool hit = true;
        for (int k = 0; k < 3 && hit; ++k) {
          const double o = axes[k].dot(-centre), d = axes[k].dot(ray), half = box.size_m[k] / 2;
          if (std::abs(d) < 1e-15) {
            hit = std::abs(o) <= half;
            continue;
          }
          double t0 = (-half - o) / d, t1 = (half - o) / d;
          if (t0 > t1) std::swap(t0, t1);
          t_near = std::max(t_near, t0);
          t_far = std::min(t_far, t1);
          hit = t_near <= t_far;
        }
        if (hit && t_near < t) {
          t = t_near;
          s.truth.at<uchar>(v, u) = 255;
          s.which.at<uchar>(v, u) = static_cast<uchar>(b + 1);
        }
      }
      s.depth.at<float>(v, u) = static_cast<float>(t * ray.z());
    }
  }
  return s;
}

TEST(ObjectMasksFromDepth, BoxOnATiltedTable) {
  const TableScene s = RenderTable(15.0, {TableBox{0.02, -0.03, {0.12, 0.08, 0.04}, 0.4}});
  const ObjectMasks m = ObjectMasksFromDepth(s.depth);
  ASSERT_EQ(m.count, 1);
  EXPECT_EQ(m.labels.type(), CV_32SC1);
  EXPECT_GT(MaskIoU(m.labels, s.truth), 0.9);
  ASSERT_TRUE(m.plane.has_value());
  EXPECT_GT(m.plane->normal_C.dot(s.normal_C), std::cos(DegToRad(0.1)));  // faces the camera
  EXPECT_NEAR(m.plane->HeightOf(Eigen::Vector3d::Zero()), s.normal_C.dot(-Eigen::Vector3d(0, 0, 0.8)), 1e-4);
  EXPECT_GT(m.plane->inlier_fraction, 0.8);
  EXPECT_EQ(m.areas_px[0], cv::countNonZero(m.labels == 1));
}

TEST(ObjectMasksFromDepth, TwoBoxesByDecreasingArea) {
  const TableScene s = RenderTable(
      -10.0, {TableBox{-0.12, 0.0, {0.06, 0.05, 0.03}, 0.0}, TableBox{0.10, 0.04, {0.14, 0.09, 0.05}, -0.7}});
  const ObjectMasks m = ObjectMasksFromDepth(s.depth);
  ASSERT_EQ(m.count, 2);
  ASSERT_EQ(m.areas_px.size(), 2u);
  EXPECT_GT(m.areas_px[0], m.areas_px[1]);
  // Label 1 is the larger box (the second one drawn).
  EXPECT_GT(MaskIoU(m.labels == 1, s.which == 2), 0.9);
  EXPECT_GT(MaskIoU(m.labels == 2, s.which == 1), 0.85);
}

// A raised platform (the simulator's cell) seen from above, the floor around it filling most of the
// frame: the whole image's largest plane is the floor, which makes the platform one huge object; the
// central window (ransac_window 0.5) finds the platform, and the box on it is the only object.
TEST(ObjectMasksFromDepth, TheCentralWindowFindsARaisedPlatformNotTheFloor) {
  const CameraIntrinsics K = KinectV1LikeIntrinsics();
  cv::Mat depth(K.height, K.width, CV_32FC1, cv::Scalar(1.0f));  // the floor, 1 m below the camera
  const cv::Rect platform(170, 130, 300, 220), box(280, 210, 60, 40);
  depth(platform).setTo(0.85f);
  depth(box).setTo(0.80f);
  cv::Mat truth = cv::Mat::zeros(depth.size(), CV_8UC1);
  truth(box).setTo(255);
  TablePlaneParams p;
  p.camera = K;
  const ObjectMasks whole = ObjectMasksFromDepth(depth, p);
  ASSERT_GE(whole.count, 1);
  EXPECT_GT(whole.areas_px[0], platform.area() / 2);  // the platform stands above the floor
  p.ransac_window = 0.5;
  const ObjectMasks central = ObjectMasksFromDepth(depth, p);
  ASSERT_EQ(central.count, 1);
  EXPECT_GT(MaskIoU(central.labels, truth), 0.85);
  ASSERT_TRUE(central.plane.has_value());
  EXPECT_NEAR(central.plane->offset_m, 0.85, 1e-3);
  EXPECT_GT(central.plane->inlier_fraction, 0.5);  // of the samples in the window
  // A window without depth is a DataError that names it.
  cv::Mat holed = depth.clone();
  holed(cv::Rect(150, 110, 340, 260)).setTo(kNaN);
  EXPECT_THAT(ErrorOf<DataError>([&] { ObjectMasksFromDepth(holed, p); }), HasSubstr("central 50%"));
  p.ransac_window = 0.0;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { ObjectMasksFromDepth(depth, p); }).find("RANSAC window"),
            std::string::npos);
}

TEST(ObjectMasksFromDepth, ToleratesNanAndZeroHoles) {
  TableScene s = RenderTable(15.0, {TableBox{0.0, 0.0, {0.12, 0.08, 0.04}, 0.3}});
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uniform(0, 1);
  for (int v = 0; v < s.depth.rows; ++v) {
    for (int u = 0; u < s.depth.cols; ++u) {
      const double r = uniform(rng);
      if (r < 0.03)
        s.depth.at<float>(v, u) = kNaN;
      else if (r < 0.06)
        s.depth.at<float>(v, u) = 0.0f;
    }
  }
  s.depth(cv::Rect(312, 232, 12, 12)).setTo(0.0f);  // a block on the box
  s.depth(cv::Rect(40, 400, 60, 40)).setTo(kNaN);   // a block on the table
  const ObjectMasks m = ObjectMasksFromDepth(s.depth);
  ASSERT_EQ(m.count, 1);
  EXPECT_GT(MaskIoU(m.labels, s.truth), 0.9);
}

TEST(ObjectMasksFromDepth, FlatTableHasNoObject) {
  const TableScene s = RenderTable(5.0, {});
  const ObjectMasks m = ObjectMasksFromDepth(s.depth);
  EXPECT_EQ(m.count, 0);
  EXPECT_EQ(cv::countNonZero(m.labels), 0);
  EXPECT_GT(m.plane->inlier_fraction, 0.99);
}

TEST(ObjectMasksFromDepth, DeterministicForASeed) {
  TableScene s = RenderTable(15.0, {TableBox{0.0, 0.0, {0.12, 0.08, 0.04}, 0.3}});
  cv::Mat noise(s.depth.size(), CV_32FC1);
  cv::RNG(5).fill(noise, cv::RNG::NORMAL, 0.0, 0.001);
  s.depth += noise;
  TablePlaneParams p;
  p.seed = 42;
  const ObjectMasks a = ObjectMasksFromDepth(s.depth, p), b = ObjectMasksFromDepth(s.depth, p);
  EXPECT_EQ(a.plane->normal_C, b.plane->normal_C);
  EXPECT_EQ(a.plane->offset_m, b.plane->offset_m);
  EXPECT_EQ(cv::countNonZero(a.labels != b.labels), 0);
  EXPECT_EQ(a.count, 1);
}

TEST(ObjectMasksFromDepth, BadInputsAreDataErrors) {
  const cv::Mat all_nan(480, 640, CV_32FC1, cv::Scalar(kNaN));
  EXPECT_THAT(ErrorOf<DataError>([&] { ObjectMasksFromDepth(all_nan); }),
              HasSubstr("too few valid depth pixels for a table plane: 0 of the 19200 sampled"));
  EXPECT_THAT(ErrorOf<DataError>([] { ObjectMasksFromDepth(cv::Mat(480, 640, CV_16UC1, cv::Scalar(800))); }),
              HasSubstr("depth image must be CV_32FC1 metres, got CV_16UC1"));
  EXPECT_THAT(ErrorOf<DataError>([] { ObjectMasksFromDepth(cv::Mat()); }), HasSubstr("an empty image"));
  EXPECT_THAT(ErrorOf<DataError>([] { ObjectMasksFromDepth(cv::Mat(240, 320, CV_32FC1, cv::Scalar(0.8))); }),
              HasSubstr("depth image is 320x240, camera is 640x480"));
  // Depths scattered through a volume: no plane holds a fifth of them.
  cv::Mat scattered(480, 640, CV_32FC1);
  cv::RNG(3).fill(scattered, cv::RNG::UNIFORM, 0.5, 1.5);
  EXPECT_THAT(ErrorOf<DataError>([&] { ObjectMasksFromDepth(scattered); }),
              HasSubstr("no table plane: the best plane holds"));
}

TEST(ObjectMasksFromDepth, BadParametersAreInvalidArguments) {
  const cv::Mat flat(480, 640, CV_32FC1, cv::Scalar(0.8));
  TablePlaneParams p;
  p.height_threshold_m = -0.01;
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] { ObjectMasksFromDepth(flat, p); }),
              HasSubstr("height threshold must be finite and > 0 m, got -0.01"));
  p = {};
  p.sample_stride_px = 0;
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] { ObjectMasksFromDepth(flat, p); }), HasSubstr("stride"));
  p = {};
  p.camera.fx = 0;
  EXPECT_THROW(ObjectMasksFromDepth(flat, p), std::invalid_argument);
}

TEST(ObjectMasksFromDepth, RangeImages) {
  // The same scene stored as distances along the rays.
  const TableScene s = RenderTable(15.0, {TableBox{0.02, -0.03, {0.12, 0.08, 0.04}, 0.4}});
  cv::Mat range(s.depth.size(), CV_32FC1);
  for (int v = 0; v < range.rows; ++v) {
    for (int u = 0; u < range.cols; ++u) {
      range.at<float>(v, u) = static_cast<float>(Deproject(s.camera, u, v, s.depth.at<float>(v, u)).norm());
    }
  }
  TablePlaneParams p;
  p.depth_value = DepthValue::kRange;
  const ObjectMasks m = ObjectMasksFromDepth(range, p);
  ASSERT_EQ(m.count, 1);
  EXPECT_GT(MaskIoU(m.labels, s.truth), 0.9);
  EXPECT_GT(m.plane->normal_C.dot(s.normal_C), std::cos(DegToRad(0.1)));
  // Read as Z, the table is no plane: none holds a fifth of the pixels within 4 mm.
  EXPECT_THROW(ObjectMasksFromDepth(range), DataError);
}

TEST(ObjectMasksFromDepth, BowedTable) {
  // The table's depth bent by up to 30 mm at the image corners: beyond the 10 mm threshold.
  TableScene s = RenderTable(10.0, {TableBox{0.0, 0.0, {0.12, 0.08, 0.04}, 0.3}});
  for (int v = 0; v < s.depth.rows; ++v) {
    for (int u = 0; u < s.depth.cols; ++u) {
      const double x = (2.0 * u - s.depth.cols) / s.depth.cols, y = (2.0 * v - s.depth.rows) / s.depth.rows;
      s.depth.at<float>(v, u) -= static_cast<float>(0.015 * (x * x + y * y));
    }
  }
  TablePlaneParams p;
  p.within_table = false;  // which would drop the corners as lying off the flat part
  EXPECT_GT(ObjectMasksFromDepth(s.depth, p).count, 1);  // the corners come up as objects
  p.bow_degree = 2;
  const ObjectMasks m = ObjectMasksFromDepth(s.depth, p);
  ASSERT_EQ(m.count, 1);
  EXPECT_GT(MaskIoU(m.labels, s.truth), 0.9);
  p.bow_degree = 5;
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] { ObjectMasksFromDepth(s.depth, p); }),
              HasSubstr("bow degree must be in [0, 4], got 5"));
}

TEST(ObjectMasksFromDepth, DepthJumpCutsABoxFromTheWallBehindIt) {
  // Looking straight down at a table 0.8 m away; the top 100 rows are a wall rising towards the
  // camera; a 100 mm box stands in front of it and covers its foot in the image.
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(0.8f));
  for (int v = 0; v < 100; ++v) depth.row(v).setTo(0.8f - 0.3f * (100 - v) / 100.0f);
  const cv::Rect box(280, 90, 80, 90);
  depth(box).setTo(0.7f);
  cv::Mat truth = cv::Mat::zeros(depth.size(), CV_8UC1);
  truth(box).setTo(255);
  TablePlaneParams p;
  const ObjectMasks m = ObjectMasksFromDepth(depth, p);
  ASSERT_EQ(m.count, 1);  // the wall lies outside the table, the box inside
  EXPECT_GT(MaskIoU(m.labels, truth), 0.9);
  p.depth_jump_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ObjectMasksFromDepth(depth, p).count, 0);  // box and wall as one: mostly off the table
  p.within_table = false;
  EXPECT_EQ(ObjectMasksFromDepth(depth, p).count, 1);  // ... or one object with the wall
}

// Cornell ships no intrinsics, and its depth images hold ranges: CornellTablePlaneParams.
TEST(ObjectMasksFromDepth, CornellFrame) {
  const std::filesystem::path tiff =
      std::filesystem::path(GRASPKIT_SHARED_DIR "/data") / "cornell/01/pcd0100d.tiff";
  if (!std::filesystem::exists(tiff))
    GTEST_SKIP() << tiff << " is not present (the Cornell data set is optional)";
  const cv::Mat depth = cv::imread(tiff.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_32FC1);
  const ObjectMasks m = ObjectMasksFromDepth(depth, CornellTablePlaneParams());
  EXPECT_GE(m.count, 1);
  ASSERT_TRUE(m.plane.has_value());
  EXPECT_GT(m.plane->inlier_fraction, 0.3);
  // Read as Z through the Kinect-like camera, the table bows beyond the inlier band.
  EXPECT_THROW(ObjectMasksFromDepth(depth), DataError);
}

TEST(LabelComponents, OpensClosesFiltersAndOrders) {
  cv::Mat bin = cv::Mat::zeros(100, 200, CV_8UC1);
  cv::rectangle(bin, cv::Rect(10, 10, 20, 20), 255, cv::FILLED);   // 400 px, first in raster order
  cv::rectangle(bin, cv::Rect(100, 40, 40, 30), 255, cv::FILLED);  // 1200 px
  cv::rectangle(bin, cv::Rect(160, 80, 5, 5), 255, cv::FILLED);    // 25 px: below min_area
  cv::line(bin, {30, 20}, {100, 55}, 255, 1);                      // a 1 px bridge: opened away
  bin.at<uchar>(50, 120) = 0;                                      // a pinhole: closed
  const ObjectMasks m = LabelComponents(bin, 5, 100);
  ASSERT_EQ(m.count, 2);
  EXPECT_EQ(m.labels.at<int>(55, 120), 1);
  EXPECT_EQ(m.labels.at<int>(50, 120), 1);
  EXPECT_EQ(m.labels.at<int>(20, 20), 2);
  EXPECT_EQ(m.labels.at<int>(82, 162), 0);
  EXPECT_EQ(m.labels.at<int>(37, 65), 0);  // on the bridge
  EXPECT_EQ(m.labels.at<int>(38, 65), 0);
  EXPECT_GT(m.areas_px[0], m.areas_px[1]);
  // Without clean-up the bridge joins them and the speck stays.
  EXPECT_EQ(LabelComponents(bin, 0, 0).count, 2);
  EXPECT_EQ(LabelComponents(bin, 0, 0).areas_px[1], 25);
  EXPECT_THROW(LabelComponents(cv::Mat(4, 4, CV_32SC1), 5, 0), std::invalid_argument);
  EXPECT_THROW(LabelComponents(bin, -1, 0), std::invalid_argument);
}

TEST(MaskIoU, CountsForegroundOfEitherType) {
  cv::Mat a = cv::Mat::zeros(10, 10, CV_8UC1), b = cv::Mat::zeros(10, 10, CV_32SC1);
  EXPECT_EQ(MaskIoU(a, b), 1.0);       // both empty
  a(cv::Rect(0, 0, 4, 5)).setTo(255);  // 20 px
  b(cv::Rect(2, 0, 4, 5)).setTo(7);    // 20 px, 10 shared
  EXPECT_NEAR(MaskIoU(a, b), 10.0 / 30.0, 1e-12);
  EXPECT_NEAR(MaskIoU(b, a), 10.0 / 30.0, 1e-12);
  EXPECT_EQ(MaskIoU(a, a), 1.0);
  EXPECT_EQ(MaskIoU(a, cv::Mat::zeros(10, 10, CV_8UC1)), 0.0);
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] { MaskIoU(a, cv::Mat::zeros(5, 10, CV_8UC1)); }),
              HasSubstr("masks differ in size: 10x10 and 10x5"));
  EXPECT_THROW(MaskIoU(a, cv::Mat::zeros(10, 10, CV_32FC1)), std::invalid_argument);
}

TEST(BackgroundDifference, OpeningRemovesSpeckle) {
  cv::Mat background(240, 320, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(background, cv::RNG::UNIFORM, 150, 200);
  cv::Mat image = background.clone();
  const cv::Rect object(100, 80, 60, 40);
  image(object).setTo(cv::Scalar(30, 60, 200));
  // Isolated single-pixel speckle (sensor noise) over the image, but for a margin round the object
  // (speckle touching it is rightly kept by an opening: it is part of a set the kernel fits in).
  const cv::Rect margin(object.x - 4, object.y - 4, object.width + 8, object.height + 8);
  for (int i = 0; i < 400; ++i) {
    const int r = rng.uniform(0, image.rows), c = rng.uniform(0, image.cols);
    if (!margin.contains({c, r})) image.at<cv::Vec3b>(r, c) = cv::Vec3b(0, 0, 0);
  }
  cv::Mat truth = cv::Mat::zeros(image.size(), CV_8UC1);
  truth(object).setTo(255);

  const cv::Mat mask = BackgroundDifferenceMask(image, background);
  EXPECT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(mask & ~truth), 0);
  EXPECT_GT(MaskIoU(mask, truth), 0.97);
  // Without the opening the speckle stays.
  BackgroundParams raw;
  raw.opening_px = 0;
  EXPECT_GT(cv::countNonZero(BackgroundDifferenceMask(image, background, raw) & ~truth), 300);

  const cv::Mat cut = ApplyForegroundMask(image, mask, cv::Scalar(0, 255, 0));
  EXPECT_EQ(cut.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(cut.at<cv::Vec3b>(100, 130), image.at<cv::Vec3b>(100, 130));
}

TEST(BackgroundDifference, SizeAndTypeErrors) {
  const cv::Mat background(480, 640, CV_8UC3, cv::Scalar::all(100)),
      image(240, 320, CV_8UC3, cv::Scalar::all(100));
  EXPECT_THAT(ErrorOf<DataError>([&] { BackgroundDifferenceMask(image, background); }),
              HasSubstr("background is 640x480, image is 320x240"));
  EXPECT_THAT(ErrorOf<DataError>([&] { BackgroundDifferenceMask(cv::Mat(240, 320, CV_8UC1), image); }),
              HasSubstr("image must be 8-bit BGR (CV_8UC3), got CV_8UC1"));
  EXPECT_THROW(BackgroundDifferenceMask(image, cv::Mat()), DataError);
  EXPECT_THROW(ApplyForegroundMask(image, cv::Mat(10, 10, CV_8UC1), {}), std::invalid_argument);
}

TEST(ObjectBoxes, AngleOfADrawnRotatedRectangle) {
  for (const double deg : {30.0, -60.0, 0.0, 75.0, -89.0, 89.0}) {
    const RotatedBox drawn{320, 240, 150, 50, DegToRad(deg)};
    cv::Mat bin = cv::Mat::zeros(480, 640, CV_8UC1);
    std::vector<cv::Point> poly;
    for (const Eigen::Vector2d& k : drawn.ToCorners()) poly.emplace_back(cvRound(k.x()), cvRound(k.y()));
    cv::fillConvexPoly(bin, poly, cv::Scalar(255));
    const std::vector<RotatedBox> boxes = ObjectBoxes(LabelComponents(bin, 0, 0));
    ASSERT_EQ(boxes.size(), 1u);
    const RotatedBox& b = boxes[0];
    EXPECT_NEAR(b.x, 320, 1.0) << deg;
    EXPECT_NEAR(b.y, 240, 1.0) << deg;
    EXPECT_NEAR(b.w, 150, 3.0) << deg;  // w is the long side (pixelised and rounded corners)
    EXPECT_NEAR(b.h, 50, 3.0) << deg;
    EXPECT_GE(b.theta, -kPi / 2);
    EXPECT_LT(b.theta, kPi / 2);
    EXPECT_LT(AngleDifferenceMod180Deg(RadToDeg(b.theta), deg), 1.0) << deg << " got " << RadToDeg(b.theta);
    // The gripper closes across: the short side, 90° from the drawn long side.
    EXPECT_LT(AngleDifferenceMod180Deg(FineAngleDeg(b), deg + 90.0), 1.0) << deg;
  }
}

TEST(ObjectBoxes, OnePerLabelInLabelOrder) {
  cv::Mat bin = cv::Mat::zeros(200, 300, CV_8UC1);
  cv::rectangle(bin, cv::Rect(10, 10, 30, 80), 255, cv::FILLED);    // upright: long side vertical
  cv::rectangle(bin, cv::Rect(100, 50, 150, 60), 255, cv::FILLED);  // wider: label 1
  const ObjectMasks m = LabelComponents(bin, 0, 0);
  const std::vector<RotatedBox> boxes = ObjectBoxes(m);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_NEAR(boxes[0].x, 174.5, 1e-3);
  EXPECT_NEAR(boxes[0].w, 150, 1e-3);
  EXPECT_NEAR(boxes[0].h, 60, 1e-3);
  EXPECT_LT(AngleDifferenceMod180Deg(RadToDeg(boxes[0].theta), 0.0), 1e-2);
  EXPECT_NEAR(boxes[1].w, 80, 1e-3);
  EXPECT_LT(AngleDifferenceMod180Deg(RadToDeg(boxes[1].theta), 90.0), 1e-2);
  EXPECT_TRUE(ObjectBoxes(ObjectMasks{}).empty());
}

TEST(ObjectMasksFromColour, HolesInTheTable) {
  // A white table with a lighting gradient, a brown carpet along the left and bottom border, a
  // black remote and a red cup on the table, and a shadow beside the remote.
  cv::Mat bgr(480, 640, CV_8UC3);
  for (int r = 0; r < bgr.rows; ++r) {
    for (int c = 0; c < bgr.cols; ++c) {
      const int level = 235 - c / 16;
      bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(level, level, level - 3);
    }
  }
  bgr(cv::Rect(0, 0, 60, 480)).setTo(cv::Scalar(60, 90, 120));
  bgr(cv::Rect(0, 430, 640, 50)).setTo(cv::Scalar(60, 90, 120));
  const cv::Rect remote(250, 150, 30, 100), shadow(280, 150, 10, 100);
  bgr(shadow).setTo(cv::Scalar(190, 190, 188));
  bgr(remote).setTo(cv::Scalar(30, 30, 30));
  cv::circle(bgr, {450, 290}, 30, cv::Scalar(40, 40, 200), cv::FILLED);
  const ObjectMasks m = ObjectMasksFromColour(bgr);
  ASSERT_EQ(m.count, 2);
  cv::Mat remote_truth = cv::Mat::zeros(bgr.size(), CV_8UC1), cup_truth = remote_truth.clone();
  remote_truth(remote).setTo(255);
  cv::circle(cup_truth, {450, 290}, 30, 255, cv::FILLED);
  EXPECT_GT(MaskIoU(m.labels == 1, remote_truth), 0.9);  // 3000 px against the cup's 2800
  EXPECT_GT(MaskIoU(m.labels == 2, cup_truth), 0.9);
  EXPECT_THROW(ObjectMasksFromColour(cv::Mat(10, 10, CV_8UC1)), std::invalid_argument);
}

TEST(MaskOverlay, TintsObjectsOnly) {
  cv::Mat bgr(100, 100, CV_8UC3, cv::Scalar(200, 200, 200));
  cv::Mat bin = cv::Mat::zeros(100, 100, CV_8UC1);
  cv::rectangle(bin, cv::Rect(30, 30, 40, 20), 255, cv::FILLED);
  const cv::Mat out = MaskOverlay(bgr, LabelComponents(bin, 0, 0));
  EXPECT_EQ(out.size(), bgr.size());
  EXPECT_NE(out.at<cv::Vec3b>(40, 50), bgr.at<cv::Vec3b>(40, 50));
  EXPECT_EQ(out.at<cv::Vec3b>(5, 5), bgr.at<cv::Vec3b>(5, 5));
  EXPECT_THROW(MaskOverlay(bgr, ObjectMasks{}), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::vision
