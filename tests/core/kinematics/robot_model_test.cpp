#include "graspkit/core/kinematics/robot_model.h"

#include <array>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/kinematics/kinematics_test_util.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/rotation.h"

namespace graspkit {
namespace {

using test::RandomJoints;

TEST(RobotModel, Ur5ForwardKinematicsAtZeroByHand) {
  // q = 0: frame 1 is Rx(π/2) at height d1; a2, a3 run along x; d4 runs along z1 = −y_B;
  // d5 along z4 = −z_B; d6 along z5 = −y_B. So p = (a2 + a3, −d4 − d6, d1 − d5) and
  // R = [x5 y5 z5] = [[1, 0, 0], [0, 0, −1], [0, 1, 0]].
  const Eigen::Isometry3d X_BT = ForwardKinematics(RobotModel::Ur5(), JointVector::Zero());
  EXPECT_TRUE(X_BT.translation().isApprox(Eigen::Vector3d(-0.81725, -0.19145, -0.005491), 1e-12));
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_TRUE(X_BT.linear().isApprox(R, 1e-12));
}

TEST(RobotModel, Ur5UprightPoseByHand) {
  // q2 = −π/2 turns the upper arm straight up: the flange sits at height d1 − a2 − a3, offset
  // by −d5 in x and −(d4 + d6) in y; x6 = −z_B, y6 = x_B, z6 = −y_B.
  JointVector q = JointVector::Zero();
  q[1] = -kPi / 2;
  const Eigen::Isometry3d X_BT = ForwardKinematics(RobotModel::Ur5(), q);
  EXPECT_TRUE(X_BT.translation().isApprox(Eigen::Vector3d(-0.09465, -0.19145, 0.906409), 1e-12));
  Eigen::Matrix3d R;
  R << 0, 1, 0, 0, 0, -1, -1, 0, 0;
  EXPECT_TRUE(X_BT.linear().isApprox(R, 1e-12));
}

TEST(RobotModel, FirstJointTurnsTheWholeArmAboutBaseZ) {
  JointVector q = JointVector::Zero();
  q[0] = kPi / 2;
  const Eigen::Isometry3d X_BT = ForwardKinematics(RobotModel::Ur5(), q);
  EXPECT_TRUE(X_BT.translation().isApprox(Eigen::Vector3d(0.19145, -0.81725, -0.005491), 1e-12));
}

TEST(RobotModel, LinkFramesAndToolAgreeWithForwardKinematics) {
  const Eigen::Isometry3d X_FT(Eigen::Translation3d(0.01, -0.02, 0.15) *
                               Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  const RobotModel model = RobotModel::Ur5e().WithTool(X_FT);
  std::mt19937 rng(3);
  for (int k = 0; k < 20; ++k) {
    const JointVector q = RandomJoints(rng, model);
    const auto X = LinkFrames(model, q);
    EXPECT_TRUE(X[0].matrix().isIdentity(0));
    const Eigen::Isometry3d X_BT = ForwardKinematics(model, q);
    EXPECT_TRUE((X[6] * X_FT).matrix().isApprox(X_BT.matrix(), 1e-12));
    // Each frame is the previous one times its DH transform.
    for (int i = 0; i < 6; ++i) {
      const DhRow& r = model.dh()[i];
      const Eigen::Isometry3d A(Eigen::AngleAxisd(q[i] + r.theta_offset, Eigen::Vector3d::UnitZ()) *
                                Eigen::Translation3d(r.a, 0, r.d) *
                                Eigen::AngleAxisd(r.alpha, Eigen::Vector3d::UnitX()));
      EXPECT_TRUE((X[i] * A).matrix().isApprox(X[i + 1].matrix(), 1e-12)) << "frame " << i + 1;
    }
  }
}

TEST(RobotModel, JacobianMatchesFiniteDifferences) {
  const RobotModel model =
      RobotModel::Ur5().WithTool(Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 0.14)));
  std::mt19937 rng(7);
  constexpr double h = 1e-6;
  for (int k = 0; k < 50; ++k) {
    const JointVector q = RandomJoints(rng, model);
    const Eigen::Matrix<double, 6, 6> J = GeometricJacobian(model, q);
    for (int i = 0; i < 6; ++i) {
      JointVector qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Eigen::Isometry3d Xp = ForwardKinematics(model, qp), Xm = ForwardKinematics(model, qm);
      const Eigen::Vector3d v = (Xp.translation() - Xm.translation()) / (2 * h);
      const Eigen::AngleAxisd aa(Xp.linear() * Xm.linear().transpose());
      const Eigen::Vector3d w = aa.angle() * aa.axis() / (2 * h);
      EXPECT_LT((J.block<3, 1>(0, i) - v).norm(), 1e-7) << "joint " << i + 1;
      EXPECT_LT((J.block<3, 1>(3, i) - w).norm(), 1e-7) << "joint " << i + 1;
    }
    Eigen::Matrix<double, 6, 6> J2;
    EXPECT_TRUE(ForwardKinematicsAndJacobian(model, q, &J2).isApprox(ForwardKinematics(model, q), 1e-14));
    EXPECT_TRUE(J2.isApprox(J, 1e-14));
  }
}

TEST(RobotModel, BuiltInArms) {
  const RobotModel ur5 = RobotModel::FromName("ur5");
  EXPECT_EQ(ur5.name(), "ur5");
  EXPECT_DOUBLE_EQ(ur5.dh()[0].d, 0.089159);
  EXPECT_DOUBLE_EQ(ur5.dh()[1].a, -0.425);
  EXPECT_DOUBLE_EQ(ur5.dh()[2].a, -0.39225);
  EXPECT_DOUBLE_EQ(ur5.dh()[3].d, 0.10915);
  EXPECT_DOUBLE_EQ(ur5.dh()[4].d, 0.09465);
  EXPECT_DOUBLE_EQ(ur5.dh()[5].d, 0.0823);
  EXPECT_TRUE(ur5.lower_limits().isApprox(JointVector::Constant(-kPi)));
  EXPECT_TRUE(ur5.upper_limits().isApprox(JointVector::Constant(kPi)));
  EXPECT_TRUE(ur5.has_ur_geometry());
  EXPECT_TRUE(ur5.X_FT().matrix().isIdentity(0));
  const RobotModel ur5e = RobotModel::FromName("ur5e");
  EXPECT_DOUBLE_EQ(ur5e.dh()[0].d, 0.1625);
  EXPECT_DOUBLE_EQ(ur5e.dh()[5].d, 0.0996);
  EXPECT_TRUE(ur5e.upper_limits().isApprox(JointVector::Constant(2 * kPi)));
  EXPECT_TRUE(ur5e.has_ur_geometry());
}

TEST(RobotModel, BadInputNamesTheValue) {
  try {
    RobotModel::FromName("ur10");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ur10"), std::string::npos);
  }
  const RobotModel ur5 = RobotModel::Ur5();
  JointVector lo = ur5.lower_limits(), hi = ur5.upper_limits();
  hi[2] = lo[2];
  EXPECT_THROW(ur5.WithLimits(lo, hi), std::invalid_argument);
  auto dh = ur5.dh();
  dh[3].d = NAN;
  EXPECT_THROW(RobotModel::FromDh("bad", dh, ur5.lower_limits(), ur5.upper_limits()), std::invalid_argument);
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 2.0;
  EXPECT_THROW(ur5.WithTool(scaled), std::invalid_argument);
}

TEST(RobotModel, DhRowDefaultsAreZeroAndAggregateOrderIsADThetaOffset) {
  const DhRow zero{};
  EXPECT_EQ(zero.a, 0.0);
  EXPECT_EQ(zero.alpha, 0.0);
  EXPECT_EQ(zero.d, 0.0);
  EXPECT_EQ(zero.theta_offset, 0.0);
  const DhRow row{0.1, 0.2, 0.3, 0.4};
  EXPECT_EQ(row.a, 0.1);
  EXPECT_EQ(row.alpha, 0.2);
  EXPECT_EQ(row.d, 0.3);
  EXPECT_EQ(row.theta_offset, 0.4);
  // A table of default rows is six coaxial joints at the origin: the tool stays at B's origin.
  const RobotModel m = RobotModel::FromDh("spinner", std::array<DhRow, 6>{}, JointVector::Constant(-kPi),
                                          JointVector::Constant(kPi));
  EXPECT_TRUE(ForwardKinematics(m, JointVector::Constant(0.3)).translation().isZero(0));
}

TEST(RobotModel, NonUrTableIsNotUrGeometry) {
  auto dh = RobotModel::Ur5().dh();
  dh[3].a = 0.05;
  const RobotModel m =
      RobotModel::FromDh("custom", dh, JointVector::Constant(-kPi), JointVector::Constant(kPi));
  EXPECT_FALSE(m.has_ur_geometry());
}

TEST(RobotModel, WrapIntoLimits) {
  const RobotModel ur5e = RobotModel::Ur5e();
  JointVector q;
  q << 7.0, -7.0, 3.0, 0.1, -0.1, 2 * kPi;
  JointVector ref = JointVector::Zero();
  ref[2] = -3.0;
  const JointVector w = ur5e.WrapIntoLimits(q, ref);
  EXPECT_NEAR(w[0], 7.0 - 2 * kPi, 1e-12);
  EXPECT_NEAR(w[1], -7.0 + 2 * kPi, 1e-12);
  EXPECT_NEAR(w[2], 3.0 - 2 * kPi, 1e-12);  // the turn nearest the reference
  EXPECT_NEAR(w[3], 0.1, 1e-12);
  EXPECT_NEAR(w[5], 0.0, 1e-12);  // 2π, 0 and −2π all fit: the one nearest the reference
  const RobotModel narrow =
      RobotModel::Ur5().WithLimits(JointVector::Constant(-0.5), JointVector::Constant(0.5));
  JointVector far = JointVector::Constant(2.0);
  const JointVector c = narrow.WrapIntoLimits(far);
  EXPECT_TRUE(narrow.WithinLimits(c));
  EXPECT_NEAR(c[0], 0.5, 1e-12);
}

}  // namespace
}  // namespace graspkit
