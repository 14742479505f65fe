// FindChessboard's canonical order on rendered views: corner k is the board's corner k however
// the board is turned in the image.
#include "graspkit/calibration/chessboard.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "calibration/board_render.h"

namespace graspkit::calibration {
namespace {

using test::BoardGeometry;

constexpr double kPi = 3.14159265358979323846;

ChessboardSpec SpecOf(const BoardGeometry& b) { return {b.cols, b.rows, b.square_m}; }

// The largest distance between detected corner k and the projection of the board's corner k.
double MaxCornerError(const ChessboardDetection& d, const std::vector<Eigen::Vector2d>& truth,
                      bool reversed = false) {
  double worst = 0;
  for (size_t k = 0; k < truth.size(); ++k) {
    const cv::Point2f& c = d.corners[reversed ? truth.size() - 1 - k : k];
    worst = std::max(worst, (Eigen::Vector2d(c.x, c.y) - truth[k]).norm());
  }
  return worst;
}

class CanonicalOrder : public ::testing::TestWithParam<std::tuple<int, int, double>> {};

TEST_P(CanonicalOrder, CornerZeroIsTheSamePhysicalCornerAtEveryRoll) {
  const auto [cols, rows, roll_deg] = GetParam();
  const BoardGeometry b{cols, rows, 0.025};
  const CameraIntrinsics K = test::TestCamera(false);
  for (const double tilt : {0.0, 0.35}) {
    const Eigen::Isometry3d X_CM =
        test::BoardPose(b, 0.6, 0.01, -0.01, roll_deg * kPi / 180, tilt, -0.5 * tilt);
    const cv::Mat image = test::RenderBoard(b, K, X_CM);
    const ChessboardDetection d = FindChessboard(image, SpecOf(b));
    ASSERT_TRUE(d.found) << d.reason << " roll " << roll_deg << " tilt " << tilt;
    EXPECT_FALSE(d.orientation_ambiguous);
    EXPECT_TRUE(d.reason.empty());
    ASSERT_EQ(d.corners.size(), static_cast<size_t>(cols * rows));
    EXPECT_LT(MaxCornerError(d, test::ProjectCorners(b, K, X_CM)), 0.25)
        << "roll " << roll_deg << " tilt " << tilt;
  }
}

INSTANTIATE_TEST_SUITE_P(Rolls, CanonicalOrder,
                         ::testing::Combine(::testing::Values(9), ::testing::Values(6),
                                            ::testing::Values(0.0, 90.0, 180.0, 200.0, -75.0)));
INSTANTIATE_TEST_SUITE_P(TallBoard, CanonicalOrder,
                         ::testing::Combine(::testing::Values(6), ::testing::Values(9),
                                            ::testing::Values(0.0, 90.0, 180.0, 200.0)));
INSTANTIATE_TEST_SUITE_P(SmallBoard, CanonicalOrder,
                         ::testing::Combine(::testing::Values(5), ::testing::Values(4),
                                            ::testing::Values(0.0, 180.0, 270.0)));

TEST(FindChessboard, SymmetricBoardIsFlaggedAndOrderedUpToAHalfTurn) {
  const BoardGeometry b{8, 6, 0.025};
  const CameraIntrinsics K = test::TestCamera(false);
  for (const double roll_deg : {0.0, 180.0, 200.0}) {
    const Eigen::Isometry3d X_CM = test::BoardPose(b, 0.6, 0, 0, roll_deg * kPi / 180, 0.2, 0.1);
    const ChessboardDetection d = FindChessboard(test::RenderBoard(b, K, X_CM), SpecOf(b));
    ASSERT_TRUE(d.found) << d.reason;
    EXPECT_TRUE(d.orientation_ambiguous);
    const auto truth = test::ProjectCorners(b, K, X_CM);
    EXPECT_LT(std::min(MaxCornerError(d, truth), MaxCornerError(d, truth, true)), 0.25)
        << "roll " << roll_deg;
  }
}

TEST(FindChessboard, ColourImagesWork) {
  const BoardGeometry b;
  const CameraIntrinsics K = test::TestCamera(false);
  const Eigen::Isometry3d X_CM = test::BoardPose(b, 0.6, 0, 0, 3.0, 0.1, 0.2);
  cv::Mat bgr;
  cv::Mat channels[] = {test::RenderBoard(b, K, X_CM), {}, {}};
  channels[1] = channels[0];
  channels[2] = channels[0];
  cv::merge(channels, 3, bgr);
  const ChessboardDetection d = FindChessboard(bgr, SpecOf(b));
  ASSERT_TRUE(d.found) << d.reason;
  EXPECT_LT(MaxCornerError(d, test::ProjectCorners(b, K, X_CM)), 0.25);
}

TEST(FindChessboard, AMissingOrWrongSizedBoardIsNotFoundWithAReason) {
  const ChessboardDetection blank =
      FindChessboard(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), {9, 6, 0.025});
  EXPECT_FALSE(blank.found);
  EXPECT_EQ(blank.reason, "chessboard of 9x6 inner corners not found");
  const BoardGeometry b;
  const cv::Mat image = test::RenderBoard(b, test::TestCamera(false), test::BoardPose(b, 0.6, 0, 0, 0, 0, 0));
  EXPECT_FALSE(FindChessboard(image, {7, 5, 0.025}).found);
}

TEST(FindChessboard, BadArgumentsThrow) {
  EXPECT_THROW(FindChessboard(cv::Mat(), {9, 6, 0.025}), std::invalid_argument);
  EXPECT_THROW(FindChessboard(cv::Mat(10, 10, CV_32FC1), {9, 6, 0.025}), std::invalid_argument);
  EXPECT_THROW(FindChessboard(cv::Mat(10, 10, CV_8UC1), {1, 6, 0.025}), std::invalid_argument);
}

TEST(FindChessboards, RejectsUndecodedWrongSizeAndBoardlessViewsWithReasons) {
  const BoardGeometry b;
  const CameraIntrinsics K = test::TestCamera(false);
  const cv::Mat good = test::RenderBoard(b, K, test::BoardPose(b, 0.6, 0, 0, 0.2, 0.1, 0));
  const std::vector<NamedImage> images = {{"a.png", good},
                                          {"b.png", cv::Mat()},
                                          {"c.png", cv::Mat(240, 320, CV_8UC1, cv::Scalar(128))},
                                          {"d.png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(128))}};
  const BoardObservations seen = FindChessboards(images, SpecOf(b));
  EXPECT_EQ(seen.image_size, cv::Size(640, 480));
  ASSERT_EQ(seen.found.size(), 1u);
  EXPECT_EQ(seen.found[0].name, "a.png");
  ASSERT_EQ(seen.rejected.size(), 3u);
  EXPECT_EQ(seen.rejected[0].name, "b.png");
  EXPECT_EQ(seen.rejected[0].reason, "could not be decoded");
  EXPECT_EQ(seen.rejected[1].reason, "image is 320x240, expected 640x480");
  EXPECT_EQ(seen.rejected[2].reason, "chessboard of 9x6 inner corners not found");
  const BoardObservations sized = FindChessboards(images, SpecOf(b), cv::Size(320, 240));
  ASSERT_EQ(sized.rejected.size(), 4u);
  EXPECT_EQ(sized.rejected[0].reason, "image is 640x480, expected 320x240");
}

// Steps (a) and (b) on every order a detector may return: rows mirrored, columns mirrored, the
// whole list reversed, and cv::findChessboardCornersSB's (which starts at the other end).
TEST(CanonicalCornerOrder, UndoesEveryRowByRowOrder) {
  const BoardGeometry b;
  const ChessboardSpec spec = SpecOf(b);
  const CameraIntrinsics K = test::TestCamera(false);
  const Eigen::Isometry3d X_CM = test::BoardPose(b, 0.6, 0, 0, 2.5, 0.3, 0.2);
  const cv::Mat image = test::RenderBoard(b, K, X_CM);
  std::vector<cv::Point2f> truth;
  for (const Eigen::Vector2d& p : test::ProjectCorners(b, K, X_CM)) truth.emplace_back(p.x(), p.y());
  std::vector<cv::Point2f> rows_mirrored, cols_mirrored, reversed(truth.rbegin(), truth.rend());
  for (int j = 0; j < b.rows; ++j) {
    for (int i = 0; i < b.cols; ++i) {
      rows_mirrored.push_back(truth[j * b.cols + (b.cols - 1 - i)]);
      cols_mirrored.push_back(truth[(b.rows - 1 - j) * b.cols + i]);
    }
  }
  for (const auto& order : {truth, rows_mirrored, cols_mirrored, reversed}) {
    EXPECT_EQ(CanonicalCornerOrder(image, spec, order), truth);
  }
  std::vector<cv::Point2f> sb;
  ASSERT_TRUE(cv::findChessboardCornersSB(image, cv::Size(b.cols, b.rows), sb));
  ChessboardDetection d;
  d.corners = CanonicalCornerOrder(image, spec, sb);
  EXPECT_LT(MaxCornerError(d, test::ProjectCorners(b, K, X_CM)), 0.25);
  EXPECT_THROW(CanonicalCornerOrder(image, spec, std::vector<cv::Point2f>(3)), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::calibration
