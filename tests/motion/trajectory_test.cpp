#include "graspkit/motion/trajectory.h"

#include <gtest/gtest.h>

#include "graspkit/core/kinematics/analytic_ik.h"

namespace graspkit::motion {
namespace {

// The elbow-up solution (as the scene's start configuration): far from the joint limits.
JointVector ElbowUp(const RobotModel& robot, const Eigen::Isometry3d& X) {
  const std::vector<JointVector> sols = AnalyticIk(robot, X);
  JointVector best = sols.at(0);
  for (const JointVector& q : sols) {
    if (LinkFrames(robot, q)[2].translation().z() > LinkFrames(robot, best)[2].translation().z()) best = q;
  }
  return best;
}

TEST(Trajectory, QuinticScalingHasZeroRateAtBothEnds) {
  EXPECT_DOUBLE_EQ(QuinticScaling(0.0), 0.0);
  EXPECT_DOUBLE_EQ(QuinticScaling(1.0), 1.0);
  EXPECT_DOUBLE_EQ(QuinticScaling(0.5), 0.5);
  EXPECT_DOUBLE_EQ(QuinticScalingRate(0.0), 0.0);
  EXPECT_DOUBLE_EQ(QuinticScalingRate(1.0), 0.0);
  EXPECT_DOUBLE_EQ(QuinticScalingRate(0.5), 15.0 / 8.0);
  // The rate is the derivative of the scaling.
  for (double tau : {0.1, 0.3, 0.7, 0.9}) {
    const double h = 1e-6;
    EXPECT_NEAR(QuinticScalingRate(tau), (QuinticScaling(tau + h) - QuinticScaling(tau - h)) / (2 * h), 1e-6);
  }
}

TEST(Trajectory, JointMoveRespectsTheSpeedLimit) {
  const JointVector q0 = JointVector::Zero();
  JointVector q1 = q0;
  q1[0] = 1.5;
  q1[3] = -0.5;
  MotionLimits limits;
  limits.joint_speed_radps = 1.0;
  limits.joint_accel_radps2 = 100.0;
  JointTrajectory traj(q0);
  const double T = traj.AddJointMove(q1, limits);
  EXPECT_NEAR(T, 15.0 / 8.0 * 1.5, 1e-12);
  JointVector q, qd;
  double peak = 0;
  for (double t = 0; t <= T; t += 0.001) {
    traj.Sample(t, &q, &qd);
    peak = std::max(peak, qd.cwiseAbs().maxCoeff());
  }
  EXPECT_LE(peak, 1.0 + 1e-9);
  EXPECT_GT(peak, 0.999);
  traj.Sample(T + 1.0, &q, &qd);  // holds the end
  EXPECT_TRUE(q.isApprox(q1));
  EXPECT_EQ(qd.norm(), 0.0);
}

TEST(Trajectory, StraightMoveKeepsTheToolOnTheLine) {
  const RobotModel robot = RobotModel::Ur5().WithTool(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.1)));
  Eigen::Isometry3d X0 = Eigen::Isometry3d::Identity();
  X0.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  X0.translation() << 0.45, 0.1, 0.3;
  Eigen::Isometry3d X1 = X0;
  X1.translation().z() = 0.15;
  JointTrajectory traj(ElbowUp(robot, X0));
  const auto err = traj.AddStraightMove(robot, X1, {});
  ASSERT_FALSE(err.has_value()) << *err;
  JointVector q, qd, q_prev;
  traj.Sample(0, &q_prev, &qd);
  for (double t = 0; t <= traj.duration(); t += 0.005) {
    traj.Sample(t, &q, &qd);
    const Eigen::Vector3d p = ForwardKinematics(robot, q).translation();
    EXPECT_NEAR(p.x(), 0.45, 2e-4) << "t=" << t;
    EXPECT_NEAR(p.y(), 0.1, 2e-4) << "t=" << t;
    EXPECT_LT((q - q_prev).cwiseAbs().maxCoeff(), 0.05);  // continuous
    q_prev = q;
  }
  EXPECT_TRUE(ForwardKinematics(robot, traj.end()).isApprox(X1, 1e-9));
}

TEST(Trajectory, StraightMoveOutOfReachIsReported) {
  const RobotModel robot = RobotModel::Ur5();
  Eigen::Isometry3d X0 = Eigen::Isometry3d::Identity();
  X0.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  X0.translation() << 0.45, 0.1, 0.3;
  JointTrajectory traj(ElbowUp(robot, X0));
  Eigen::Isometry3d far = X0;
  far.translation().x() = 1.5;
  const std::optional<std::string> err = traj.AddStraightMove(robot, far, {});
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("no IK solution at"), std::string::npos) << *err;
  EXPECT_EQ(traj.duration(), 0.0);  // unchanged
}

}  // namespace
}  // namespace graspkit::motion
