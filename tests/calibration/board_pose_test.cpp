// BoardPoseInCamera: solvePnP on rendered and on exactly projected corners.
#include "graspkit/calibration/board_pose.h"

#include <gtest/gtest.h>

#include "calibration/board_render.h"
#include "graspkit/calibration/chessboard.h"
#include "graspkit/calibration/hand_eye.h"

namespace graspkit::calibration {
namespace {

std::vector<cv::Point2f> ToCv(const std::vector<Eigen::Vector2d>& px) {
  std::vector<cv::Point2f> out;
  for (const Eigen::Vector2d& p : px) out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  return out;
}

TEST(BoardPoseInCamera, ExactCornersGiveThePoseWithDistortion) {
  const test::BoardGeometry b;
  const CameraIntrinsics K = test::TestCamera(true);
  for (const Eigen::Isometry3d& X_CM : test::VariedBoardPoses(b, 5, 2)) {
    const BoardPose pose =
        BoardPoseInCamera(ToCv(test::ProjectCorners(b, K, X_CM)), {b.cols, b.rows, b.square_m}, K);
    const PoseDifference d = DifferenceBetween(pose.X_CM, X_CM);
    EXPECT_LT(d.translation_mm, 0.01);
    EXPECT_LT(d.rotation_deg, 0.002);
    EXPECT_LT(pose.rms_px, 1e-3);
  }
}

TEST(BoardPoseInCamera, RenderedViewGivesThePoseToASubMillimetre) {
  const test::BoardGeometry b;
  const CameraIntrinsics K = test::TestCamera(false);
  const Eigen::Isometry3d X_CM = test::BoardPose(b, 0.55, 0.01, 0.0, 2.0, 0.3, -0.2);
  const ChessboardSpec spec{b.cols, b.rows, b.square_m};
  const ChessboardDetection d = FindChessboard(test::RenderBoard(b, K, X_CM), spec);
  ASSERT_TRUE(d.found);
  const BoardPose pose = BoardPoseInCamera(d.corners, spec, K);
  EXPECT_LT(DifferenceBetween(pose.X_CM, X_CM).translation_mm, 0.5);
  EXPECT_LT(DifferenceBetween(pose.X_CM, X_CM).rotation_deg, 0.1);
  EXPECT_LT(pose.rms_px, 0.15);
}

TEST(BoardPoseInCamera, BadArgumentsThrow) {
  const CameraIntrinsics K = test::TestCamera(false);
  EXPECT_THROW(BoardPoseInCamera(std::vector<cv::Point2f>(10), {9, 6, 0.025}, K), std::invalid_argument);
  EXPECT_THROW(BoardPoseInCamera(std::vector<cv::Point2f>(54), {9, 6, 0.025}, CameraIntrinsics{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::calibration
