// cv::calibrateCamera behind CalibrateIntrinsics, on rendered views with a known camera.
#include "graspkit/calibration/intrinsics_calibration.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "calibration/board_render.h"
#include "graspkit/core/error.h"

namespace graspkit::calibration {
namespace {

std::vector<NamedImage> RenderViews(const test::BoardGeometry& b, const CameraIntrinsics& K, int n,
                                    unsigned seed) {
  std::vector<NamedImage> views;
  const std::vector<Eigen::Isometry3d> poses = test::VariedBoardPoses(b, n, seed);
  for (int k = 0; k < n; ++k)
    views.push_back({"view_" + std::to_string(k) + ".png", test::RenderBoard(b, K, poses[k])});
  return views;
}

TEST(CalibrateIntrinsics, RecoversADistortedCamera) {
  const test::BoardGeometry b;
  const CameraIntrinsics truth = test::TestCamera(true);
  std::vector<NamedImage> views = RenderViews(b, truth, 12, 7);
  views.insert(views.begin() + 3, {"blank.png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(200))});
  const IntrinsicsCalibration c = CalibrateIntrinsics(views, {b.cols, b.rows, b.square_m});
  const CameraIntrinsics& K = c.K;
  std::printf(
      "[ measured ] fx %.3f (%.4f %%)  fy %.3f (%.4f %%)  cx %.3f  cy %.3f  k1 %.4f  k2 %.4f  rms %.4f px\n",
      K.fx, 100 * (K.fx - truth.fx) / truth.fx, K.fy, 100 * (K.fy - truth.fy) / truth.fy, K.cx, K.cy,
      K.distortion[0], K.distortion[1], c.rms_px);
  EXPECT_NEAR(K.fx, truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(K.fy, truth.fy, 0.005 * truth.fy);
  EXPECT_NEAR(K.cx, truth.cx, 2.0);
  EXPECT_NEAR(K.cy, truth.cy, 2.0);
  EXPECT_EQ(K.width, 640);
  EXPECT_EQ(K.height, 480);
  ASSERT_EQ(K.distortion.size(), 5u);
  EXPECT_NEAR(K.distortion[0], truth.distortion[0], 0.02);
  EXPECT_LT(c.rms_px, 0.2);
  ASSERT_EQ(c.views.size(), 12u);
  for (const ViewReprojection& v : c.views) EXPECT_LT(v.rms_px, 0.3) << v.name;
  ASSERT_EQ(c.rejected.size(), 1u);
  EXPECT_EQ(c.rejected[0].name, "blank.png");
  EXPECT_EQ(c.rejected[0].reason, "chessboard of 9x6 inner corners not found");
  EXPECT_NO_THROW(K.Validate());
}

TEST(CalibrateIntrinsics, DistortionModelsGiveTheirCoefficientCounts) {
  const test::BoardGeometry b;
  const CameraIntrinsics truth = test::TestCamera(false);
  const BoardObservations seen = FindChessboards(RenderViews(b, truth, 6, 3), {b.cols, b.rows, b.square_m});
  ASSERT_EQ(seen.found.size(), 6u);
  const ChessboardSpec spec{b.cols, b.rows, b.square_m};
  for (const auto& [model, count] :
       std::vector<std::pair<DistortionModel, size_t>>{{DistortionModel::kNone, 0},
                                                       {DistortionModel::kFour, 4},
                                                       {DistortionModel::kFive, 5},
                                                       {DistortionModel::kRational, 8}}) {
    IntrinsicsParams params;
    params.distortion = model;
    const IntrinsicsCalibration c = CalibrateIntrinsics(seen.found, seen.image_size, spec, params);
    EXPECT_EQ(c.K.distortion.size(), count);
    if (model == DistortionModel::kNone) {
      EXPECT_NEAR(c.K.fx, truth.fx, 0.005 * truth.fx);
      EXPECT_LT(c.rms_px, 0.2);
    }
  }
}

TEST(CalibrateIntrinsics, FewerThanThreeUsableViewsIsADataErrorNamingTheCount) {
  const test::BoardGeometry b;
  std::vector<NamedImage> views = RenderViews(b, test::TestCamera(false), 2, 5);
  views.push_back({"broken.png", cv::Mat()});
  try {
    CalibrateIntrinsics(views, {b.cols, b.rows, b.square_m});
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(),
                 "intrinsics calibration needs at least 3 views with the board found, got 2 of 3 "
                 "(broken.png: could not be decoded)");
  }
}

TEST(CalibrateIntrinsics, BadArgumentsThrow) {
  const ChessboardSpec spec{9, 6, 0.025};
  IntrinsicsParams params;
  params.min_views = 2;
  EXPECT_THROW(CalibrateIntrinsics(std::vector<BoardObservation>{}, cv::Size(640, 480), spec, params),
               std::invalid_argument);
  const std::vector<BoardObservation> short_views(3, BoardObservation{"v", std::vector<cv::Point2f>(5)});
  EXPECT_THROW(CalibrateIntrinsics(short_views, cv::Size(640, 480), spec), std::invalid_argument);
  EXPECT_THROW(CalibrateIntrinsics(short_views, cv::Size(0, 480), spec), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::calibration
