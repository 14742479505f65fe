#include "graspkit/core/kinematics/analytic_ik.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/kinematics/kinematics_test_util.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/rotation.h"

namespace graspkit {
namespace {

using test::RandomJoints;
using test::WrappedDistance;

void ExpectReaches(const RobotModel& model, const JointVector& q, const Eigen::Isometry3d& X_BT) {
  ASSERT_TRUE(q.allFinite()) << q.transpose();
  EXPECT_TRUE(model.WithinLimits(q)) << q.transpose();
  const Eigen::Isometry3d X = ForwardKinematics(model, q);
  EXPECT_LT((X.translation() - X_BT.translation()).norm(), 1e-8);
  EXPECT_LT(RotationDistance(X.linear(), X_BT.linear()), 1e-8);
}

class AnalyticIkOnArm : public ::testing::TestWithParam<const char*> {};

TEST_P(AnalyticIkOnArm, EveryBranchReachesThePoseAndOneIsTheOriginal) {
  const Eigen::Isometry3d X_FT(Eigen::Translation3d(0.0, 0.01, 0.12) *
                               Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const RobotModel model = RobotModel::FromName(GetParam()).WithTool(X_FT);
  std::mt19937 rng(42);
  int eight = 0;
  for (int k = 0; k < 500; ++k) {
    const JointVector q_true = RandomJoints(rng, model);
    const Eigen::Isometry3d X_BT = ForwardKinematics(model, q_true);
    const std::vector<JointVector> sols = AnalyticIk(model, X_BT);
    ASSERT_FALSE(sols.empty()) << "q = " << q_true.transpose();
    ASSERT_LE(sols.size(), 8u);
    eight += sols.size() == 8;
    double nearest = 1e9;
    for (const JointVector& q : sols) {
      ExpectReaches(model, q, X_BT);
      nearest = std::min(nearest, WrappedDistance(q, q_true));
    }
    EXPECT_LT(nearest, 1e-6) << "the generating joints are not among the branches: " << q_true.transpose();
  }
  EXPECT_GT(eight, 300);  // most poses have all eight branches (near the boundary some vanish)
}

INSTANTIATE_TEST_SUITE_P(Arms, AnalyticIkOnArm, ::testing::Values("ur5", "ur5e"));

TEST(AnalyticIk, NearestBranchIsTheCurrentOne) {
  const RobotModel model = RobotModel::Ur5();
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int k = 0; k < 200; ++k) {
    const JointVector q_true = RandomJoints(rng, model);
    JointVector q_now = q_true;
    for (int i = 0; i < 6; ++i) q_now[i] += noise(rng);
    const auto q = NearestAnalyticIk(model, ForwardKinematics(model, q_true), q_now);
    ASSERT_TRUE(q.has_value());
    // Near ±π the true joints may sit across the wrap; compare modulo 2π.
    EXPECT_LT(WrappedDistance(*q, q_true), 1e-6);
  }
}

TEST(AnalyticIk, NearestTakesTheTurnClosestToTheCurrentJoints) {
  const RobotModel ur5e = RobotModel::Ur5e();  // ±2π: every joint has two representatives
  JointVector q_true;
  q_true << -0.3, -1.2, 1.1, -0.4, 1.3, 0.2;
  JointVector q_now = q_true;
  q_now[0] += 2 * kPi;
  q_now[5] -= 2 * kPi;
  const auto q = NearestAnalyticIk(ur5e, ForwardKinematics(ur5e, q_true), q_now);
  ASSERT_TRUE(q.has_value());
  EXPECT_LT((*q - q_now).cwiseAbs().maxCoeff(), 1e-6);
  // AnalyticIk itself wraps to the representative nearest zero.
  for (const JointVector& s : AnalyticIk(ur5e, ForwardKinematics(ur5e, q_true))) {
    EXPECT_LE(s.cwiseAbs().maxCoeff(), kPi + 1e-12);
  }
}

TEST(AnalyticIk, WristSingularityGivesFiniteSolutions) {
  const RobotModel model = RobotModel::Ur5();
  JointVector q_true;
  q_true << 0.4, -1.0, 1.2, 0.3, 0.0, 0.9;  // q5 = 0: joints 4 and 6 aligned
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, q_true);
  const std::vector<JointVector> sols = AnalyticIk(model, X_BT);
  ASSERT_FALSE(sols.empty());
  for (const JointVector& q : sols) ExpectReaches(model, q, X_BT);
  // At the singularity q6 is free: the nearest solution keeps the current q6.
  JointVector q_now = q_true;
  q_now[5] = 0.9;
  const auto q = NearestAnalyticIk(model, X_BT, q_now);
  ASSERT_TRUE(q.has_value());
  EXPECT_NEAR((*q)[5], 0.9, 1e-9);
  ExpectReaches(model, *q, X_BT);
}

TEST(AnalyticIk, ShoulderSingularityAndFullStretchGiveFiniteSolutions) {
  const RobotModel model = RobotModel::Ur5();
  // Upper arm vertical and q4 = π/2: the wrist centre lies d4 from the base axis, so the two
  // shoulder branches merge.
  JointVector shoulder;
  shoulder << 0.3, -kPi / 2, 0.0, kPi / 2, 0.7, 0.2;
  // q3 = 0: the elbow fully stretched, the two elbow branches merge.
  JointVector stretched;
  stretched << -1.0, -0.6, 0.0, 0.5, -1.1, 2.0;
  JointVector both;  // shoulder and wrist singular together
  both << 0.0, -kPi / 2, 0.0, kPi / 2, 0.0, 0.0;
  for (const JointVector& q_true : {shoulder, stretched, both}) {
    const Eigen::Isometry3d X_BT = ForwardKinematics(model, q_true);
    const std::vector<JointVector> sols = AnalyticIk(model, X_BT);
    ASSERT_FALSE(sols.empty()) << q_true.transpose();
    for (const JointVector& q : sols) ExpectReaches(model, q, X_BT);
  }
}

TEST(AnalyticIk, UnreachableAndOutOfLimitsGiveNothing) {
  const RobotModel model = RobotModel::Ur5();
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 1.5, 0.0, 0.3;
  EXPECT_TRUE(AnalyticIk(model, far).empty());
  EXPECT_FALSE(NearestAnalyticIk(model, far, JointVector::Zero()).has_value());
  // Reachable by the full arm, but joint 1 limited to [−0.2, 0.2] while every branch needs
  // q1 ≈ 2 or q1 ≈ 2 + π − 2·asin(d4/r).
  JointVector q_true;
  q_true << 2.0, -1.0, 1.0, 0.5, 1.0, 0.0;
  JointVector lo = model.lower_limits(), hi = model.upper_limits();
  lo[0] = -0.2;
  hi[0] = 0.2;
  const RobotModel limited = model.WithLimits(lo, hi);
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, q_true);
  EXPECT_FALSE(AnalyticIk(model, X_BT).empty());
  EXPECT_TRUE(AnalyticIk(limited, X_BT).empty());
}

TEST(AnalyticIk, BadArgumentsThrow) {
  auto dh = RobotModel::Ur5().dh();
  dh[4].a = 0.01;
  const RobotModel odd =
      RobotModel::FromDh("odd", dh, JointVector::Constant(-kPi), JointVector::Constant(kPi));
  EXPECT_THROW(AnalyticIk(odd, Eigen::Isometry3d::Identity()), std::invalid_argument);
  Eigen::Isometry3d nan_pose = Eigen::Isometry3d::Identity();
  nan_pose.translation().x() = NAN;
  EXPECT_THROW(AnalyticIk(RobotModel::Ur5(), nan_pose), std::invalid_argument);
  EXPECT_THROW(
      NearestAnalyticIk(RobotModel::Ur5(), Eigen::Isometry3d::Identity(), JointVector::Constant(NAN)),
      std::invalid_argument);
}

}  // namespace
}  // namespace graspkit
