// The pieces around a calibration that `calibrate` uses: the board size as text, a folder of
// views read one file at a time, and the reports.
#include "graspkit/calibration/calibration_report.h"

#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "error_of.h"
#include "graspkit/core/error.h"
#include "test_util.h"

namespace graspkit::calibration {
namespace {
namespace fs = std::filesystem;
using test::ErrorOf;

TEST(ParseBoardSize, TwoIntegersOfAtLeastTwoAroundAnX) {
  ChessboardSpec board{0, 0, 0.02};
  ASSERT_TRUE(ParseBoardSize("9x6", board));
  EXPECT_EQ(board.cols, 9);
  EXPECT_EQ(board.rows, 6);
  EXPECT_DOUBLE_EQ(board.square_m, 0.02);
  for (const char* bad : {"9by6", "1x6", "9x", "x6", "9x6x", "+9x6", "9x 6", "10000x6", "9x1001", ""}) {
    ChessboardSpec b{3, 3, 0.02};
    EXPECT_FALSE(ParseBoardSize(bad, b)) << bad;
    EXPECT_EQ(b.cols, 3) << bad;
  }
}

TEST(BoardFromSize, TheSizeAndTheSquareOrOneLineNamingTheText) {
  const ChessboardSpec board = BoardFromSize("9x6", 0.025);
  EXPECT_EQ(board.cols, 9);
  EXPECT_EQ(board.rows, 6);
  EXPECT_DOUBLE_EQ(board.square_m, 0.025);
  try {
    BoardFromSize("9by6", 0.025);
    FAIL() << "9by6 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "must be COLSxROWS inner corners, both integers >= 2 (e.g. 9x6), got \"9by6\"");
  }
}

TEST(CalibrationImages, ListedInNameOrderAnyCase) {
  test::TempDir tmp;
  const cv::Mat px(4, 4, CV_8UC1, cv::Scalar(7));
  for (const char* name : {"b.PNG", "a.jpg", "c.tiff"}) ASSERT_TRUE(cv::imwrite((tmp.path() / name).string(), px));
  std::ofstream(tmp.path() / "notes.txt") << "not an image";
  const std::vector<fs::path> images = ListCalibrationImages(tmp.path(), "--images");
  ASSERT_EQ(images.size(), 3u);
  EXPECT_EQ(images[0].filename(), "a.jpg");
  EXPECT_EQ(images[2].filename(), "c.tiff");
  EXPECT_EQ(ErrorOf<DataError>([&] { ListCalibrationImages(tmp.path() / "none", "--images"); }),
            "--images: " + (tmp.path() / "none").string() + " does not exist");
  EXPECT_EQ(ErrorOf<DataError>([&] { CheckImageFolder(tmp.path() / "notes.txt", "views"); }),
            "views: " + (tmp.path() / "notes.txt").string() + " is not a folder");
  fs::create_directories(tmp.path() / "empty");
  EXPECT_EQ(ErrorOf<DataError>([&] { ListCalibrationImages(tmp.path() / "empty", "--images"); }),
            "--images: no .png, .jpg, .jpeg, .bmp, .tif or .tiff images in " + (tmp.path() / "empty").string());
}

TEST(CalibrationImages, MissingAndCorruptFilesAreRejectedWithTheReason) {
  test::TempDir tmp;
  std::ofstream(tmp.path() / "broken.png") << "broken";
  ASSERT_TRUE(cv::imwrite((tmp.path() / "plain.png").string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(200))));
  const BoardObservations seen =
      FindChessboardsInFiles(tmp.path(), {"gone.png", "broken.png", "plain.png"}, ChessboardSpec{9, 6, 0.025});
  EXPECT_TRUE(seen.found.empty());
  ASSERT_EQ(seen.rejected.size(), 3u);
  EXPECT_EQ(seen.rejected[0].name, "gone.png");
  EXPECT_EQ(seen.rejected[0].reason, "file not found");
  EXPECT_EQ(seen.rejected[1].reason.find(tmp.path().string()), std::string::npos) << seen.rejected[1].reason;
  EXPECT_EQ(seen.rejected[2].reason, "chessboard of 9x6 inner corners not found");
  EXPECT_EQ(RejectedViewsToJson(seen.rejected)[0]["image"], "gone.png");
}

TEST(CalibrationFolder, TooFewViewsAndNamedFolders) {
  test::TempDir tmp;
  ASSERT_TRUE(cv::imwrite((tmp.path() / "plain.png").string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(200))));
  const ChessboardSpec board{9, 6, 0.025};
  const std::string e =
      ErrorOf<DataError>([&] { CalibrateIntrinsicsFromFolder(tmp.path(), "--images", board, IntrinsicsParams{}); });
  EXPECT_NE(e.find("intrinsics calibration needs at least 3 views"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf<DataError>([&] {
              CalibrateHandEyeFromFolder(tmp.path() / "none", "views", {}, board, CameraIntrinsics{},
                                         HandEyeSetup::kEyeToHand, HandEyeMethod::kPark);
            }),
            "views: " + (tmp.path() / "none").string() + " does not exist");
}

TEST(CalibrationReport, DistortionModelNames) {
  EXPECT_EQ(ParseDistortionModel("0"), DistortionModel::kNone);
  EXPECT_EQ(ParseDistortionModel("4"), DistortionModel::kFour);
  EXPECT_EQ(ParseDistortionModel("5"), DistortionModel::kFive);
  EXPECT_EQ(ParseDistortionModel("8"), DistortionModel::kRational);
  EXPECT_EQ(ErrorOf<std::invalid_argument>([] { ParseDistortionModel("6"); }),
            "distortion: expected 0, 4, 5 or 8 coefficients, got \"6\"");
}

TEST(CalibrationReport, TheOutputFileNamesTheCameraTransform) {
  BoardViewsHandEye r;
  r.comparison.chosen.X_camera = Eigen::Isometry3d::Identity();
  r.comparison.chosen.X_camera.translation() << 0.1, 0.2, 0.3;
  const nlohmann::json j = HandEyeOutputJson(r, HandEyeSetup::kEyeInHand);
  ASSERT_TRUE(j.contains("X_FC"));
  EXPECT_DOUBLE_EQ(j["X_FC"][1][3].get<double>(), 0.2);
}

TEST(CalibrationReport, NamesAndWarnings) {
  EXPECT_EQ(CameraTransformName(HandEyeSetup::kEyeToHand), "X_BC");
  EXPECT_EQ(BoardTransformName(HandEyeSetup::kEyeToHand), "X_FM");
  EXPECT_EQ(CameraTransformName(HandEyeSetup::kEyeInHand), "X_FC");
  EXPECT_EQ(BoardTransformName(HandEyeSetup::kEyeInHand), "X_BM");
  const ChessboardSpec board{8, 6, 0.025};
  EXPECT_EQ(SymmetricBoardWarning(board, false).rfind("a 8x6 board (cols + rows even) looks the same", 0), 0u);
  EXPECT_NE(SymmetricBoardWarning(board, true).find("use an asymmetric board such as 9x6"), std::string::npos);
}

TEST(CalibrationReport, IntrinsicsTextAndJson) {
  IntrinsicsCalibration c;
  c.K = CameraIntrinsics{600, 601, 320, 240, 640, 480, {0.1, -0.2, 0, 0}};
  c.rms_px = 0.12345;
  c.views = {{"a.png", 0.1}, {"b.png", 0.2}};
  c.rejected = {{"c.png", "chessboard of 9x6 inner corners not found"}};
  const ChessboardSpec board{9, 6, 0.025};
  const std::string text = FormatIntrinsicsReport(c, board, 3);
  EXPECT_EQ(text.rfind("intrinsics from 2 of 3 images (board 9x6 inner corners, 25.0 mm squares)\n", 0), 0u) << text;
  for (const char* line : {"rejected             c.png: chessboard", "RMS reprojection     0.1235 px\n",
                           "fx fy                600.000 601.000 px\n", "distortion           k1 0.1  k2 -0.2  p1 0  p2 0\n",
                           "  a.png                          0.1000\n"}) {
    EXPECT_NE(text.find(line), std::string::npos) << line << " in\n" << text;
  }
  const nlohmann::json j = IntrinsicsReportToJson(c, board, 3);
  EXPECT_EQ(j["images"], 3);
  EXPECT_EQ(j["camera"]["fy"], 601.0);
  EXPECT_EQ(j["views"].size(), 2u);
  EXPECT_EQ(j["rejected"][0]["image"], "c.png");
  EXPECT_TRUE(j["distortion_inverts_everywhere"].get<bool>());
}

}  // namespace
}  // namespace graspkit::calibration
