#include "graspkit/motion/grasp_plan.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "graspkit/core/angles.h"
#include "graspkit/core/rotation.h"

namespace graspkit::motion {
namespace {

// A top-down grasp at p_BG, its closing direction at `yaw` about −z_B.
GripperPose TopDown(const Eigen::Vector3d& p_BG, double yaw) {
  GripperPose pose;
  pose.X_BG.linear() = (Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()) *
                        Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()))
                           .toRotationMatrix();
  pose.X_BG.translation() = p_BG;
  pose.opening_m = 0.05;
  return pose;
}

RobotModel Arm() {
  Eigen::Isometry3d X_FT = Eigen::Isometry3d::Identity();
  X_FT.translation().z() = 0.15;
  return RobotModel::Ur5().WithTool(X_FT);
}

TEST(GraspPlan, ReachesThePreGraspAndGraspPosesByForwardKinematics) {
  const RobotModel robot = Arm();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(0.3, 0.55), y(-0.3, 0.3), yaw(-kPi, kPi);
  for (int i = 0; i < 40; ++i) {
    const GripperPose pose = TopDown({x(rng), y(rng), 0.05}, yaw(rng));
    const GraspPlan plan = PlanGrasp(robot, pose, HomeJoints());
    ASSERT_TRUE(plan) << plan.reason;
    const Eigen::Isometry3d pre = ForwardKinematics(robot, plan.q_pre);
    const Eigen::Isometry3d at = ForwardKinematics(robot, plan.q_grasp);
    EXPECT_LT((pre.translation() - plan.X_BT_pre.translation()).norm(), 1e-6);
    EXPECT_LT(RotationDistance(pre.linear(), plan.X_BT_pre.linear()), 1e-6);
    EXPECT_LT((at.translation() - plan.X_BT_grasp.translation()).norm(), 1e-6);
    // The pre-grasp is approach_height_m back along the approach, the grasp grasp_depth_m beyond.
    const Eigen::Vector3d approach = pose.X_BG.linear().col(2);
    EXPECT_NEAR((plan.X_BT_grasp.translation() - pose.X_BG.translation()).dot(approach), 0.015, 1e-12);
    EXPECT_NEAR((plan.X_BT_grasp.translation() - plan.X_BT_pre.translation()).norm(), 0.10, 1e-12);
    // The approach axis is kept whichever of θ and θ + π was taken.
    EXPECT_LT((plan.X_BT_grasp.linear().col(2) - approach).norm(), 1e-12);
  }
}

TEST(GraspPlan, FlipTakesTheNearerOfThetaAndThetaPlusPi) {
  const RobotModel robot = Arm();
  const GripperPose a = TopDown({0.45, 0.1, 0.05}, 0.3);
  const GripperPose b = TopDown({0.45, 0.1, 0.05}, 0.3 + kPi);
  const GraspPlan pa = PlanGrasp(robot, a, HomeJoints());
  const GraspPlan pb = PlanGrasp(robot, b, HomeJoints());
  ASSERT_TRUE(pa && pb);
  EXPECT_NE(pa.flipped, pb.flipped);  // the same grasp, reached with the same joints
  EXPECT_LT((pa.q_pre - pb.q_pre).norm(), 1e-9);
  GraspPlanParams no_flip;
  no_flip.allow_flip = false;
  const GraspPlan fixed = PlanGrasp(robot, pa.flipped ? a : b, HomeJoints(), no_flip);
  ASSERT_TRUE(fixed);
  EXPECT_FALSE(fixed.flipped);
  EXPECT_GT((fixed.q_pre - HomeJoints()).norm(), (pa.q_pre - HomeJoints()).norm() - 1e-12);
}

TEST(GraspPlan, TableClearanceRaisesALowTarget) {
  GraspPlanParams params;
  params.table_z_m = 0.0;
  params.fingertip_clearance_m = 0.003;
  params.tcp_to_fingertip_m = 0.02;
  const GraspPlan plan = PlanGrasp(Arm(), TopDown({0.45, 0.0, 0.01}, 0.0), HomeJoints(), params);
  ASSERT_TRUE(plan) << plan.reason;
  EXPECT_TRUE(plan.raised);
  EXPECT_NEAR(plan.X_BT_grasp.translation().z(), 0.023, 1e-12);
}

TEST(GraspPlan, FailuresComeBackAsAStatusWithAReason) {
  const RobotModel robot = Arm();
  const GraspPlan far = PlanGrasp(robot, TopDown({2.0, 0.0, 0.05}, 0.0), HomeJoints());
  EXPECT_EQ(far.status, GraspPlanStatus::kOutOfReach);
  EXPECT_NE(far.reason.find("reach"), std::string::npos) << far.reason;
  const GraspPlan just_out = PlanGrasp(robot, TopDown({1.1, 0.0, 0.05}, 0.0), HomeJoints());
  EXPECT_EQ(just_out.status, GraspPlanStatus::kUnreachable);
  EXPECT_NE(just_out.reason.find("no IK solution for the pre-grasp pose at (1.1"), std::string::npos)
      << just_out.reason;
  // A shoulder limited to ±0.1 rad cannot turn to a target at 90° to the side.
  JointVector lo = robot.lower_limits(), hi = robot.upper_limits();
  lo[0] = -0.1;
  hi[0] = 0.1;
  const RobotModel stiff = robot.WithLimits(lo, hi);
  JointVector q0 = HomeJoints();
  const GraspPlan limited = PlanGrasp(stiff, TopDown({0.0, 0.45, 0.05}, 0.0), q0);
  EXPECT_EQ(limited.status, GraspPlanStatus::kOutOfJointLimits) << limited.reason;
  GripperPose sideways = TopDown({0.45, 0.0, 0.05}, 0.0);
  sideways.X_BG.linear() = Eigen::Matrix3d::Identity();  // approach +z_B: from below
  EXPECT_EQ(PlanGrasp(robot, sideways, HomeJoints()).status, GraspPlanStatus::kNotFromAbove);
  EXPECT_STREQ(ToString(GraspPlanStatus::kOutOfJointLimits), "out_of_joint_limits");
}

TEST(GraspPlan, BadArgumentsThrow) {
  const RobotModel robot = Arm();
  GripperPose pose = TopDown({0.45, 0.0, 0.05}, 0.0);
  GraspPlanParams bad;
  bad.approach_height_m = 0.0;
  EXPECT_THROW(PlanGrasp(robot, pose, HomeJoints(), bad), std::invalid_argument);
  JointVector q = HomeJoints();
  q[2] = std::nan("");
  EXPECT_THROW(PlanGrasp(robot, pose, q), std::invalid_argument);
  pose.X_BG.translation().x() = std::nan("");
  EXPECT_THROW(PlanGrasp(robot, pose, HomeJoints()), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::motion
