// `graspkit dataset masks`: object masks of a folder of Cornell-style frames, by depth, by colour,
// or both with the colour masks' IoU against the depth ones; and its errors.
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_util.h"
#include "graspkit/core/camera.h"
#include "graspkit/vision/object_masks.h"
#include "test_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The box's footprint in the image: its top face, 40 mm above the table.
const cv::Rect kBox(280, 200, 90, 60);

// pcd0001: a white table with a dark box on it, and its depth as Cornell stores it (ranges, read
// through CornellTablePlaneParams' camera); pcd0002: the same image without depth.
class MasksCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const CameraIntrinsics K = vision::CornellTablePlaneParams().camera;
    cv::Mat depth(K.height, K.width, CV_32FC1);
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        const double z = kBox.contains({u, v}) ? 0.86 : 0.90;  // the table is the plane Z = 0.9 m
        depth.at<float>(v, u) = static_cast<float>(Deproject(K, u, v, z).norm());
      }
    }
    cv::Mat rgb(K.height, K.width, CV_8UC3, cv::Scalar(225, 228, 230));
    rgb(kBox).setTo(cv::Scalar(40, 40, 45));
    ASSERT_TRUE(cv::imwrite(In("pcd0001r.png").string(), rgb));
    ASSERT_TRUE(cv::imwrite(In("pcd0001d.tiff").string(), depth));
    ASSERT_TRUE(cv::imwrite(In("pcd0002r.png").string(), rgb));
    fs::create_directories(in_.path() / "empty");
  }
  fs::path In(const std::string& name) const { return in_.path() / name; }
  fs::path Out(const std::string& name) const { return out_.path() / name; }
  std::string Masks(const std::string& extra) const {
    return "dataset masks " + Quote(in_.path()) + " -o " + Quote(out_.path()) + " " + extra;
  }
  static double IoUWithBox(const cv::Mat& labels) {
    cv::Mat box = cv::Mat::zeros(labels.size(), CV_8UC1);
    box(kBox).setTo(255);
    cv::Mat labels32;
    labels.convertTo(labels32, CV_32S);
    return vision::MaskIoU(labels32, box);
  }
  TempDir in_, out_;
};

TEST_F(MasksCli, BothMethodsReportTheColourIoU) {
  const RunResult r = RunGraspkit(Masks("--method both --json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["images"], 2);
  EXPECT_EQ(j["by_depth"], 1);
  EXPECT_EQ(j["by_colour"], 1);
  EXPECT_EQ(j["iou_images"], 1);
  EXPECT_GT(j["mean_colour_iou"].get<double>(), 0.9);
  const nlohmann::json& first = j["per_image"][0];
  EXPECT_EQ(first["image"], "pcd0001");
  EXPECT_EQ(first["method"], "depth");
  EXPECT_EQ(first["objects"], 1);
  EXPECT_EQ(first["colour_objects"], 1);
  EXPECT_GT(first["plane_inlier_fraction"].get<double>(), 0.9);
  EXPECT_EQ(j["per_image"][1]["method"], "colour");
  EXPECT_FALSE(j["per_image"][1].contains("colour_iou"));

  // The label images: 16-bit, 1 on the box, 0 on the table.
  const cv::Mat mask = cv::imread(Out("pcd0001mask.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_16UC1);
  EXPECT_EQ(mask.at<uint16_t>(230, 325), 1);
  EXPECT_EQ(mask.at<uint16_t>(20, 20), 0);
  EXPECT_GT(IoUWithBox(mask), 0.9);
  EXPECT_GT(IoUWithBox(cv::imread(Out("pcd0001colourmask.png").string(), cv::IMREAD_UNCHANGED)), 0.9);
  EXPECT_GT(IoUWithBox(cv::imread(Out("pcd0002mask.png").string(), cv::IMREAD_UNCHANGED)), 0.9);
  const cv::Mat overlay = cv::imread(Out("pcd0001overlay.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(overlay.type(), CV_8UC3);
  EXPECT_EQ(overlay.size(), mask.size());
  EXPECT_TRUE(fs::exists(Out("pcd0001colouroverlay.png")));
  EXPECT_TRUE(fs::exists(Out("pcd0002overlay.png")));
  EXPECT_FALSE(fs::exists(Out("pcd0002colourmask.png")));
}

TEST_F(MasksCli, DepthSkipsImagesWithoutDepth) {
  const RunResult r = RunGraspkit(Masks(""));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(
      r.out,
      "masked 1 of 2 image(s) (1 by depth, 0 by colour; 1 skipped: no depth; 0 failed), 1 object(s), to " +
          out_.path().string() + "\n");
  EXPECT_TRUE(fs::exists(Out("pcd0001mask.png")));
  EXPECT_FALSE(fs::exists(Out("pcd0002mask.png")));
  const RunResult j = RunGraspkit(Masks("--json"));
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_EQ(j.json()["skipped_no_depth"], nlohmann::json::array({"pcd0002"}));
  EXPECT_TRUE(j.json()["mean_colour_iou"].is_null());
}

TEST_F(MasksCli, TextReportOfBothListsEachImage) {
  const RunResult r = RunGraspkit(Masks("--method both"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("pcd0001  depth 1 object(s), colour 1, colour IoU "));
  EXPECT_THAT(r.out, HasSubstr("; colour vs depth mask IoU: mean "));
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;
}

TEST_F(MasksCli, HeightThresholdAboveTheBoxFindsNothing) {
  const RunResult r = RunGraspkit(Masks("--height-mm 60 --json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["objects"], 0);
  const RunResult low = RunGraspkit(Masks("--height-mm 20 --json"));
  ASSERT_EQ(low.code, 0) << low.err;
  EXPECT_EQ(low.json()["objects"], 1);
}

TEST_F(MasksCli, ABadDepthImageIsReportedAndTheRestGoesOn) {
  ASSERT_TRUE(cv::imwrite(In("pcd0003r.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(220))));
  ASSERT_TRUE(cv::imwrite(In("pcd0003d.tiff").string(), cv::Mat(240, 320, CV_32FC1, cv::Scalar(0.9))));
  const RunResult r = RunGraspkit(Masks("--json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("graspkit: warning: pcd0003: ", 0), 0u) << r.err;
  EXPECT_THAT(r.err, HasSubstr("is 320x240, expected 640x480"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.json()["failed"][0]["image"], "pcd0003");
  EXPECT_EQ(r.json()["by_depth"], 1);
}

TEST_F(MasksCli, Errors) {
  ExpectOneLineError(RunGraspkit("dataset masks " + Quote(In("missing")) + " -o " + Quote(out_.path())), 1,
                     "not a folder: " + In("missing").string());
  ExpectOneLineError(RunGraspkit("dataset masks " + Quote(In("empty")) + " -o " + Quote(out_.path())), 1,
                     "empty: no pcdNNNNr.png image");
  for (const char* bad : {"-1", "0", "abc", "nan"}) {
    ExpectOneLineError(RunGraspkit(Masks(std::string("--height-mm ") + bad)), 2, "--height-mm");
  }
  ExpectOneLineError(RunGraspkit(Masks("--height-mm abc")), 2, "\"abc\" is not a number");
  ExpectOneLineError(RunGraspkit(Masks("--method hue")), 2, "--method");
  // Only images without depth, and the depth method: nothing to do.
  fs::remove(In("pcd0001d.tiff"));
  ExpectOneLineError(RunGraspkit(Masks("")), 1, "no image has depth (pcdNNNNd.tiff); --method colour");
  EXPECT_EQ(RunGraspkit(Masks("--method colour")).code, 0);
}

}  // namespace
}  // namespace graspkit::test
