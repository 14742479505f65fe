// A folder's object masks as a library call (what `dataset masks` runs), the folder's images, and
// the labels as predictions (`dataset to-pred`).
#include "graspkit/data/cornell_masks.h"

#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "error_of.h"
#include "graspkit/core/camera.h"
#include "graspkit/core/error.h"
#include "graspkit/data/cornell.h"
#include "graspkit/data/dataset_stats.h"
#include "test_util.h"

namespace graspkit {
namespace {
namespace fs = std::filesystem;
using test::TempDir;

// The box's footprint: its top face, 40 mm above a table 0.9 m from the camera.
const cv::Rect kBox(280, 200, 90, 60);

// pcd0001: a white table with a dark box, and its depth as Cornell stores it (ranges through
// CornellTablePlaneParams' camera); pcd0002: the same image without depth.
void WriteFrames(const fs::path& dir) {
  const CameraIntrinsics K = vision::CornellTablePlaneParams().camera;
  cv::Mat depth(K.height, K.width, CV_32FC1);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const double z = kBox.contains({u, v}) ? 0.86 : 0.90;
      depth.at<float>(v, u) = static_cast<float>(Deproject(K, u, v, z).norm());
    }
  }
  cv::Mat rgb(K.height, K.width, CV_8UC3, cv::Scalar(225, 228, 230));
  rgb(kBox).setTo(cv::Scalar(40, 40, 45));
  ASSERT_TRUE(cv::imwrite((dir / "pcd0001r.png").string(), rgb));
  ASSERT_TRUE(cv::imwrite((dir / "pcd0001d.tiff").string(), depth));
  ASSERT_TRUE(cv::imwrite((dir / "pcd0002r.png").string(), rgb));
}

TEST(CornellImages, ListsTheFolderByIdWithoutLabels) {
  TempDir tmp;
  const cv::Mat px(4, 4, CV_8UC3, cv::Scalar::all(9));
  for (const char* name : {"pcd0010r.png", "pcd0002r.png", "pcd0002d.png", "x0003r.png", "pcd00004r.png"}) {
    ASSERT_TRUE(cv::imwrite((tmp.path() / name).string(), px));
  }
  fs::create_directories(tmp.path() / "01");
  ASSERT_TRUE(cv::imwrite((tmp.path() / "01" / "pcd0001r.png").string(), px));  // not a sub-folder's
  const std::vector<fs::path> images = ListCornellImages(tmp.path());
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[0].filename(), "pcd0002r.png");
  EXPECT_EQ(images[1].filename(), "pcd0010r.png");
  EXPECT_EQ(test::ErrorOf<DataError>([&] { ListCornellImages(tmp.path() / "01" / "none"); }),
            "not a folder: " + (tmp.path() / "01" / "none").string());
  fs::create_directories(tmp.path() / "empty");
  EXPECT_EQ(test::ErrorOf<DataError>([&] { ListCornellImages(tmp.path() / "empty"); }),
            (tmp.path() / "empty").string() + ": no pcdNNNNr.png image");
}

TEST(CornellMasks, DepthSkipsImagesWithoutDepth) {
  TempDir in, out;
  WriteFrames(in.path());
  const CornellMasksReport r = MaskCornellImages(ListCornellImages(in.path()), out.path());
  EXPECT_EQ(r.images, 2);
  ASSERT_EQ(r.masked.size(), 1u);
  EXPECT_EQ(r.masked[0].image, "pcd0001");
  EXPECT_EQ(r.masked[0].method, MaskMethod::kDepth);
  EXPECT_EQ(r.masked[0].objects, 1);
  EXPECT_GT(*r.masked[0].plane_inlier_fraction, 0.9);
  EXPECT_FALSE(r.masked[0].colour_iou.has_value());
  EXPECT_EQ(r.skipped_no_depth, std::vector<std::string>{"pcd0002"});
  EXPECT_EQ(r.by_depth, 1);
  EXPECT_EQ(r.iou_images, 0);
  const cv::Mat mask = cv::imread((out.path() / "pcd0001mask.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_16UC1);
  EXPECT_EQ(mask.at<uint16_t>(230, 325), 1);
  EXPECT_EQ(mask.at<uint16_t>(20, 20), 0);
  EXPECT_TRUE(fs::exists(out.path() / "pcd0001overlay.png"));
  EXPECT_FALSE(fs::exists(out.path() / "pcd0002mask.png"));
  EXPECT_TRUE(CornellMasksReportToJson(r)["mean_colour_iou"].is_null());
}

TEST(CornellMasks, BothComparesTheColourMasksAndReportsBadImages) {
  TempDir in, out;
  WriteFrames(in.path());
  // A depth image of the wrong size: reported, and the others go on.
  ASSERT_TRUE(cv::imwrite((in.path() / "pcd0003r.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(220))));
  ASSERT_TRUE(cv::imwrite((in.path() / "pcd0003d.tiff").string(), cv::Mat(240, 320, CV_32FC1, cv::Scalar(0.9))));
  CornellMaskParams params;
  params.method = ParseMaskMethod("both");
  const CornellMasksReport r = MaskCornellImages(ListCornellImages(in.path()), out.path(), params);
  ASSERT_EQ(r.masked.size(), 2u);
  EXPECT_EQ(r.masked[0].method, MaskMethod::kDepth);
  EXPECT_EQ(*r.masked[0].colour_objects, 1);
  EXPECT_GT(*r.masked[0].colour_iou, 0.9);
  EXPECT_EQ(r.masked[1].method, MaskMethod::kColour);
  EXPECT_EQ(r.by_depth, 1);
  EXPECT_EQ(r.by_colour, 1);
  EXPECT_EQ(r.iou_images, 1);
  EXPECT_DOUBLE_EQ(r.mean_colour_iou, *r.masked[0].colour_iou);
  ASSERT_EQ(r.failed.size(), 1u);
  EXPECT_EQ(r.failed[0].image, "pcd0003");
  EXPECT_NE(r.failed[0].reason.find("is 320x240, expected 640x480"), std::string::npos) << r.failed[0].reason;
  EXPECT_TRUE(fs::exists(out.path() / "pcd0001colourmask.png"));
  EXPECT_FALSE(fs::exists(out.path() / "pcd0002colourmask.png"));
  const nlohmann::json j = CornellMasksReportToJson(r);
  EXPECT_EQ(j["per_image"][0]["colour_objects"], 1);
  EXPECT_FALSE(j["per_image"][1].contains("colour_iou"));
  EXPECT_EQ(j["failed"][0]["image"], "pcd0003");
  const std::string text = FormatCornellMasksReport(r, "out");
  EXPECT_NE(text.find("pcd0001  depth 1 object(s), colour 1, colour IoU "), std::string::npos) << text;
  EXPECT_NE(text.find("masked 2 of 3 image(s) (1 by depth, 1 by colour; 0 skipped: no depth; 1 failed)"),
            std::string::npos) << text;
  EXPECT_NE(text.find("to out; colour vs depth mask IoU: mean "), std::string::npos) << text;
}

TEST(CornellMasks, MethodNames) {
  for (const MaskMethod m : {MaskMethod::kDepth, MaskMethod::kColour, MaskMethod::kBoth}) {
    EXPECT_EQ(ParseMaskMethod(MaskMethodName(m)), m);
  }
  EXPECT_EQ(test::ErrorOf<std::invalid_argument>([] { ParseMaskMethod("hue"); }),
            "unknown mask method \"hue\" (depth, colour or both)");
}

TEST(LabelsAsPredictions, ScoreOneAndMovedZero) {
  TempDir tmp;
  test::WriteSample(tmp.path(), 11, true);
  test::WriteSample(tmp.path(), 12, false);
  const std::vector<CornellSample> samples = ScanCornell(tmp.path());
  const auto self = LabelsAsPredictions(samples);
  ASSERT_EQ(self.size(), 2u);
  EXPECT_EQ(self.at("pcd0011").size(), 2u);
  EXPECT_DOUBLE_EQ(ScorePredictions(self, samples, "self").AccuracyTable().at("0.25"), 1.0);
  const auto moved = LabelsAsPredictions(samples, 100, 0);
  EXPECT_DOUBLE_EQ(moved.at("pcd0012")[0].x, self.at("pcd0012")[0].x + 100);
  EXPECT_DOUBLE_EQ(ScorePredictions(moved, samples, "moved").AccuracyTable().at("0.25"), 0.0);
}

TEST(CornellStats, JsonAndTextReports) {
  TempDir tmp;
  test::WriteSample(tmp.path(), 101, true);
  const CornellStats s = ComputeCornellStats(ScanCornell(tmp.path()));
  const nlohmann::json j = CornellStatsToJson(s);
  EXPECT_EQ(j["images"], 1);
  EXPECT_EQ(j["positive"], 2);
  EXPECT_DOUBLE_EQ(j["w_px"]["min"].get<double>(), 20.0);
  EXPECT_TRUE(CornellStatsToJson(CornellStats{})["w_px"]["min"].is_null());
  const std::string text = FormatCornellStats(s);
  EXPECT_EQ(text.rfind("images                 1 (1 with depth)\n", 0), 0u) << text;
  EXPECT_NE(text.find("w (opening) px             20.0     20.0     20.0\n"), std::string::npos) << text;
}

}  // namespace
}  // namespace graspkit
