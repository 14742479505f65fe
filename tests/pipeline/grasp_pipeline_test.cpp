#include "graspkit/pipeline/grasp_pipeline.h"

#include <cmath>
#include <memory>
#include <stdexcept>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "graspkit/vision/synthetic_scene.h"

namespace graspkit {
namespace {

// A detector that returns what the test says (GPD's seam: any backend behind the interface).
class FixedDetector : public nets::GraspDetector {
 public:
  explicit FixedDetector(std::vector<Grasp> grasps) : grasps_(std::move(grasps)) {}
  std::vector<Grasp> DetectTimed(const cv::Mat&, nets::DetectionTiming* timing) override {
    if (timing) *timing = {1.0, 2.0};
    return grasps_;
  }
  std::string Describe() const override { return "fixed"; }
  const nets::ModelConfig& config() const override { return config_; }

 private:
  std::vector<Grasp> grasps_;
  nets::ModelConfig config_;
};

RobotModel Arm() {
  Eigen::Isometry3d X_FT = Eigen::Isometry3d::Identity();
  X_FT.translation().z() = 0.15;
  return RobotModel::Ur5().WithTool(X_FT);
}

class Pipeline : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = MakeSyntheticScene();
    input_.bgr = scene_.rgb;
    input_.depth = scene_.depth;
    input_.camera = scene_.camera;
    input_.X_BC = scene_.X_BC;
    input_.robot = Arm();
    params_.plan.table_z_m = 0.0;
  }
  GraspPipeline Make(std::vector<Grasp> grasps) {
    return GraspPipeline(std::make_unique<FixedDetector>(std::move(grasps)), params_);
  }
  SyntheticScene scene_;
  PipelineInput input_;
  PipelineParams params_;
};

TEST_F(Pipeline, ImageToJointsOnTheBuiltInScene) {
  GraspPipeline pipeline = Make({scene_.grasp});
  const PipelineResult r = pipeline.Run(input_);
  ASSERT_EQ(r.objects.size(), 1u);
  const ObjectGrasp& o = r.objects.front();
  ASSERT_TRUE(o) << ToString(o.status) << ": " << o.reason;
  EXPECT_EQ(r.detection.total_ms, 2.0);
  // The pose is the box's top centre (the scene is exact), the joints reach the planned tool poses.
  EXPECT_LT((o.pose->X_BG.translation() - scene_.X_BO.translation()).norm(), 2e-3);
  EXPECT_GT(o.pose->opening_m, 0.05);
  const Eigen::Isometry3d at = ForwardKinematics(*input_.robot, o.plan->q_grasp);
  EXPECT_LT((at.translation() - o.plan->X_BT_grasp.translation()).norm(), 1e-6);
  const Eigen::Isometry3d pre = ForwardKinematics(*input_.robot, o.plan->q_pre);
  EXPECT_LT((pre.translation() - o.plan->X_BT_pre.translation()).norm(), 1e-6);
  EXPECT_GT(pre.translation().z(), at.translation().z() + 0.09);
}

TEST_F(Pipeline, EachMissingInputStopsThePartThatNeedsIt) {
  PipelineInput image_only;
  image_only.bgr = scene_.rgb;
  EXPECT_EQ(Make({scene_.grasp}).Run(image_only).objects.front().status, ObjectStatus::kImageOnly);
  PipelineInput no_robot = input_;
  no_robot.robot.reset();
  const ObjectGrasp pose_only = Make({scene_.grasp}).Run(no_robot).objects.front();
  EXPECT_EQ(pose_only.status, ObjectStatus::kPoseOnly);
  EXPECT_TRUE(pose_only.pose.has_value());
  EXPECT_EQ(Make({}).Run(input_).objects.front().status, ObjectStatus::kNoGrasp);
}

TEST_F(Pipeline, NoValidDepthAtTheCentreIsAStatusNotAGuess) {
  params_.depth_window.half_window_px = 1;  // inside the scene's 5x5 NaN hole at the grasp centre
  const ObjectGrasp o = Make({scene_.grasp}).Run(input_).objects.front();
  EXPECT_EQ(o.status, ObjectStatus::kNoDepth);
  EXPECT_NE(o.reason.find("no valid depth"), std::string::npos) << o.reason;
  EXPECT_FALSE(o.pose.has_value());
  Grasp outside = scene_.grasp;
  outside.x = -5;
  EXPECT_EQ(Make({outside}).Run(input_).objects.front().status, ObjectStatus::kNoDepth);
}

TEST_F(Pipeline, AnUnreachablePoseIsReportedPerObject) {
  Eigen::Isometry3d far = scene_.X_BC;
  far.translation().x() += 2.0;  // the same picture, two metres further from the arm
  input_.X_BC = far;
  const ObjectGrasp o = Make({scene_.grasp}).Run(input_).objects.front();
  EXPECT_EQ(o.status, ObjectStatus::kOutOfReach) << o.reason;
  EXPECT_TRUE(o.pose.has_value());
  EXPECT_FALSE(o);
}

TEST_F(Pipeline, ObjectLabelsGiveOneGraspPerObject) {
  cv::Mat labels(scene_.rgb.size(), CV_8UC1, cv::Scalar(0));
  cv::rectangle(labels, cv::Rect(100, 100, 60, 60), cv::Scalar(3), cv::FILLED);
  cv::rectangle(labels, cv::Rect(400, 300, 60, 60), cv::Scalar(7), cv::FILLED);
  input_.object_labels = labels;
  input_.depth = cv::Mat();  // the image part only
  Grasp off{300, 50, 40, 10, 0, 0.99}, on3{130, 130, 40, 10, 0, 0.5}, on3b{120, 120, 40, 10, 0, 0.7},
      on7{430, 330, 40, 10, 0, 0.4};
  const PipelineResult r = Make({off, on3b, on3, on7}).Run(input_);
  ASSERT_EQ(r.objects.size(), 2u);
  EXPECT_EQ(r.objects[0].label, 3);
  EXPECT_DOUBLE_EQ(r.objects[0].grasp->score, 0.7);  // the best on the object, not the best overall
  EXPECT_EQ(r.objects[1].label, 7);
  EXPECT_DOUBLE_EQ(r.objects[1].grasp->x, 430);
  EXPECT_EQ(r.ranked.size(), 4u);
}

TEST_F(Pipeline, InputsThatDoNotFitAreErrorsNamingBothSizes) {
  GraspPipeline pipeline = Make({scene_.grasp});
  PipelineInput small = input_;
  small.depth = cv::Mat(240, 320, CV_32FC1, cv::Scalar(0.5));
  try {
    pipeline.Run(small);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("640x480"), std::string::npos) << e.what();
  }
  PipelineInput no_camera = input_;
  no_camera.camera.reset();
  EXPECT_THROW(pipeline.Run(no_camera), DataError);
  PipelineInput grey = input_;
  grey.bgr = cv::Mat(480, 640, CV_8UC1);
  EXPECT_THROW(pipeline.Run(grey), std::invalid_argument);
  PipelineInput empty;
  EXPECT_THROW(pipeline.Run(empty), std::invalid_argument);
  PipelineInput float_labels = input_;
  float_labels.object_labels = cv::Mat(480, 640, CV_32FC1);
  EXPECT_THROW(pipeline.Run(float_labels), std::invalid_argument);
  EXPECT_THROW(GraspPipeline(nullptr, params_), std::invalid_argument);
}

TEST_F(Pipeline, PlanImageGraspNeedsNoDetector) {
  const ObjectGrasp o = PlanImageGrasp(scene_.grasp, input_, params_);
  ASSERT_TRUE(o) << o.reason;
  const ObjectGrasp via = Make({scene_.grasp}).Run(input_).objects.front();
  EXPECT_LT((o.plan->q_grasp - via.plan->q_grasp).norm(), 1e-12);
  // A grasp of no size is refused, with depth or without (issue 25 item 8).
  Grasp flat = scene_.grasp;
  flat.w = 0;
  EXPECT_THROW(PlanImageGrasp(flat, input_, params_), std::invalid_argument);
  PipelineInput image_only;
  image_only.bgr = input_.bgr;
  flat = scene_.grasp;
  flat.h = 0;
  EXPECT_THROW(PlanImageGrasp(flat, image_only, params_), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit
