#include "graspkit/vision/draw.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "graspkit/core/error.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/vision/image_io.h"
#include "graspkit/vision/image_view.h"
#include "graspkit/vision/synthetic_scene.h"

namespace graspkit {
namespace {

TEST(Draw, JawsRedOpeningBlue) {
  cv::Mat img(100, 100, CV_8UC3, cv::Scalar(0, 0, 0));
  DrawStyle style;
  style.draw_centre = false;
  style.thickness_px = 1;
  DrawGrasps(img, {{50, 50, 40, 20, 0.0}}, style);  // opening along x: edges y = 40 and y = 60
  EXPECT_GT(img.at<cv::Vec3b>(40, 50)[0], 100);  // blue on an opening edge
  EXPECT_LT(img.at<cv::Vec3b>(40, 50)[2], 50);
  EXPECT_GT(img.at<cv::Vec3b>(50, 30)[2], 100);  // red on a jaw plate (x = 30)
  EXPECT_LT(img.at<cv::Vec3b>(50, 30)[0], 50);
  EXPECT_EQ(img.at<cv::Vec3b>(50, 50), cv::Vec3b(0, 0, 0));
}

// An image output is checked up front: its extension, then the folder it goes into.
TEST(ImageIo, ImageOutputChecksNameAndFolder) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  EXPECT_NO_THROW(CheckImageOutput("-o", dir / "out.PNG"));
  try {
    CheckImageOutput("-o", dir / "out.txt");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("-o: ", 0), 0u) << e.what();
  }
  EXPECT_THROW(CheckImageOutput("-o", dir / "graspkit-no-such-folder" / "out.png"), DataError);
}

TEST(Draw, RejectsBadImages) {
  cv::Mat empty;
  EXPECT_THROW(DrawGrasps(empty, {}), std::invalid_argument);
  cv::Mat gray(10, 10, CV_8UC1);
  EXPECT_THROW(DrawGrasps(gray, {}), std::invalid_argument);
}

TEST(ImageView, DepthViewChecksType) {
  cv::Mat d(4, 6, CV_32FC1, cv::Scalar(1.5));
  const DepthImageView v = ViewOfDepth(d);
  EXPECT_EQ(v.width, 6);
  EXPECT_EQ(v.at(5, 3), 1.5f);
  // A region of interest keeps the parent's stride.
  const cv::Mat roi = d(cv::Rect(1, 1, 3, 2));
  EXPECT_EQ(ViewOfDepth(roi).row_stride, 6u);
  EXPECT_THROW(ViewOfDepth(cv::Mat(2, 2, CV_64FC1)), std::invalid_argument);
  EXPECT_THROW(ViewOfDepth(cv::Mat()), std::invalid_argument);
}

TEST(SyntheticScene, GraspMapsToTheBoxTop) {
  const SyntheticScene s = MakeSyntheticScene();
  EXPECT_EQ(s.depth.size(), cv::Size(640, 480));
  const GripperPose pose = GraspToBase(s.grasp, ViewOfDepth(s.depth), s.camera, s.X_BC);
  EXPECT_LT((pose.X_BG.translation() - s.X_BO.translation()).norm(), 2e-3);
  // The opening is across the box: perpendicular to the box's long axis.
  EXPECT_NEAR(pose.X_BG.linear().col(0).dot(s.X_BO.linear().col(0)), 0.0, 1e-2);
  EXPECT_NEAR(pose.opening_m, 0.07, 2e-3);
}

}  // namespace
}  // namespace graspkit
