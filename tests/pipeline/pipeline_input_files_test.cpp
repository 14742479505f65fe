// ReadPipelineInput: the files of one run read and checked before any model is loaded.
#include "graspkit/pipeline/pipeline_input_files.h"

#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "error_of.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/error.h"
#include "test_util.h"

namespace graspkit {
namespace {

class InputFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    cv::imwrite(Path("r.png"), cv::Mat(48, 64, CV_8UC3, cv::Scalar(40, 80, 120)));
    cv::imwrite(Path("d.tiff"), cv::Mat(48, 64, CV_32FC1, cv::Scalar(0.6)));
    CameraIntrinsics K;
    K.fx = K.fy = 60;
    K.cx = 32;
    K.cy = 24;
    K.width = 64;
    K.height = 48;
    std::ofstream(Path("camera.json")) << IntrinsicsToJson(K).dump();
    Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
    X_BC.translation().z() = 0.8;
    std::ofstream(Path("X_BC.json")) << HandEyeToJson(X_BC).dump();
    files_.rgb = Path("r.png");
  }
  std::string Path(const std::string& name) const { return (dir_.path() / name).string(); }
  void WithDepth() {
    files_.depth = Path("d.tiff");
    files_.camera = Path("camera.json");
    files_.hand_eye = Path("X_BC.json");
  }
  test::TempDir dir_;
  PipelineInputFiles files_;
};

TEST_F(InputFiles, TheImageAloneIsAnImageOnlyInput) {
  const PipelineInput in = ReadPipelineInput(files_);
  EXPECT_EQ(in.bgr.size(), cv::Size(64, 48));
  EXPECT_TRUE(in.depth.empty());
  EXPECT_FALSE(in.camera.has_value());
  EXPECT_FALSE(in.robot.has_value());
}

TEST_F(InputFiles, DepthCameraHandEyeAndTheArmAreRead) {
  WithDepth();
  files_.robot = "ur5e";
  files_.tool_m = 0.2;
  JointVector q = JointVector::Zero();
  q[1] = -1.0;
  files_.q_current = q;
  std::vector<std::string> warnings;
  const PipelineInput in = ReadPipelineInput(files_, &warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_TRUE(in.camera.has_value());
  EXPECT_EQ(in.camera->width, 64);
  ASSERT_TRUE(in.X_BC.has_value());
  EXPECT_DOUBLE_EQ(in.X_BC->translation().z(), 0.8);
  EXPECT_FLOAT_EQ(in.depth.at<float>(10, 10), 0.6f);
  ASSERT_TRUE(in.robot.has_value());
  EXPECT_DOUBLE_EQ(in.q_current[1], -1.0);
}

TEST_F(InputFiles, EachBadFileIsOneErrorNamingIt) {
  files_.rgb = Path("none.png");
  std::string e = test::ErrorOf<DataError>([&] { ReadPipelineInput(files_); });
  EXPECT_NE(e.find("none.png"), std::string::npos) << e;
  files_.rgb = Path("r.png");
  WithDepth();
  std::ofstream(Path("camera.json")) << R"({"fx": 60})";
  e = test::ErrorOf<DataError>([&] { ReadPipelineInput(files_); });
  EXPECT_NE(e.find("camera intrinsics: missing keys \"fy\""), std::string::npos) << e;
  files_.camera.clear();
  EXPECT_THROW(ReadPipelineInput(files_), std::invalid_argument);  // depth without intrinsics
  files_ = {};
  files_.rgb = Path("r.png");
  files_.robot = "ur5";
  EXPECT_THROW(ReadPipelineInput(files_), std::invalid_argument);  // an arm without depth
  files_.robot.clear();
  cv::imwrite(Path("bg.png"), cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 0)));
  files_.background = Path("bg.png");
  EXPECT_ANY_THROW(ReadPipelineInput(files_));  // not the image's size
}

}  // namespace
}  // namespace graspkit
