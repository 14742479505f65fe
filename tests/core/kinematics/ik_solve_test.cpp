#include "graspkit/core/kinematics/ik_solve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "core/kinematics/kinematics_test_util.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "graspkit/core/rotation.h"
#include "error_of.h"

namespace graspkit {
namespace {

using test::ErrorOf;

using test::RandomJoints;
using test::WrappedDistance;

// FK(q) ≈ X_BT to the paper's a3 = 0.001 mm and a4 = 0.1°, checked here by hand.
void ExpectReaches(const RobotModel& model, const JointVector& q, const Eigen::Isometry3d& X_BT) {
  ASSERT_TRUE(q.allFinite()) << q.transpose();
  EXPECT_TRUE(model.WithinLimits(q, 1e-9)) << q.transpose();
  const Eigen::Isometry3d X = ForwardKinematics(model, q);
  EXPECT_LE((X.translation() - X_BT.translation()).norm(), 1e-6);
  EXPECT_LE(RotationDistance(X.linear(), X_BT.linear()), DegToRad(0.1));
}

TEST(IkSolver, NamesRoundTrip) {
  for (const IkSolver s : kIkSolvers) EXPECT_EQ(ParseIkSolver(ToString(s)), s);
  EXPECT_STREQ(ToString(IkSolver::kAnalytic), "analytic");
  EXPECT_STREQ(ToString(IkSolver::kGaNewton), "ga-newton");
  EXPECT_STREQ(ToString(IkSolver::kNewton), "newton");
}

TEST(IkSolver, UnknownNameThrowsNamingItAndTheAllowedOnes) {
  const std::string msg = ErrorOf<std::invalid_argument>([] { ParseIkSolver("magic"); });
  for (const char* want : {"\"magic\"", "analytic", "ga-newton", "newton"}) {
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
  }
  EXPECT_THROW(ParseIkSolver("Analytic"), std::invalid_argument);  // case-sensitive
  EXPECT_THROW(ParseIkSolver(""), std::invalid_argument);
}

TEST(ParseToolPose, MetresAndFixedAxisAnglesInRadiansOrDegrees) {
  const Eigen::Isometry3d X = ParseToolPose("0.4 -0.1 0.3 0.1 -0.2 0.3", "--pose", false);
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(0.4, -0.1, 0.3)));
  EXPECT_TRUE(X.linear().isApprox(RotationFromRpy(0.1, -0.2, 0.3), 1e-12));
  const Eigen::Isometry3d D = ParseToolPose("0.4 -0.1 0.3 90 0 -45", "--pose", true);
  EXPECT_TRUE(D.linear().isApprox(RotationFromRpy(kPi / 2, 0, -kPi / 4), 1e-12));
  const std::string msg = ErrorOf<std::invalid_argument>([] { ParseToolPose("1 2 3", "--pose", true); });
  EXPECT_NE(msg.find("--pose"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(m, deg)"), std::string::npos) << msg;
}

class SolveIkBySolver : public ::testing::TestWithParam<IkSolver> {};

TEST_P(SolveIkBySolver, ForwardKinematicsOfTheAnswerIsTheTarget) {
  const IkSolver solver = GetParam();
  const RobotModel model = RobotModel::Ur5();
  std::mt19937 rng(20240611);
  for (int k = 0; k < 25; ++k) {
    const JointVector q_true = RandomJoints(rng, model);
    const Eigen::Isometry3d X_BT = ForwardKinematics(model, q_true);
    IkRequest request;
    request.solver = solver;
    request.ga_newton.seed = 7 + k;
    // Newton is local: it starts near the truth (inside the limits).
    if (solver == IkSolver::kNewton) {
      request.q_current = (q_true + JointVector::Constant(0.05))
                              .cwiseMin(model.upper_limits())
                              .cwiseMax(model.lower_limits());
    }
    const IkSolveResult r = SolveIk(model, X_BT, request);
    ASSERT_TRUE(r.success()) << ToString(solver) << ", pose " << k << ": " << r.ik.reason;
    EXPECT_TRUE(static_cast<bool>(r));
    EXPECT_EQ(r.solver, solver);
    EXPECT_TRUE(r.ik.reason.empty());
    EXPECT_TRUE(r.check.ok);
    EXPECT_TRUE(r.check.within_limits);
    EXPECT_GE(r.time_ms, 0.0);
    ExpectReaches(model, r.ik.q, X_BT);
    // The check agrees with an independent one.
    const IkCheck again = CheckIkSolution(model, X_BT, r.ik.q);
    EXPECT_EQ(again.position_m, r.check.position_m);
    EXPECT_EQ(again.orientation_rad, r.check.orientation_rad);
    if (solver == IkSolver::kAnalytic) {
      ASSERT_FALSE(r.branches.empty());
      ASSERT_LE(r.branches.size(), 8u);
      for (const JointVector& q : r.branches) ExpectReaches(model, q, X_BT);
      double nearest = 1e9;
      for (const JointVector& q : r.branches) nearest = std::min(nearest, WrappedDistance(q, r.ik.q));
      EXPECT_LT(nearest, 1e-9);
      EXPECT_LT(r.ik.error.position_m, 1e-8);
    } else {
      EXPECT_TRUE(r.branches.empty());
      EXPECT_GE(r.ik.newton_iterations, 0);
      EXPECT_GE(r.ik.rounds, 1);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllSolvers, SolveIkBySolver, ::testing::ValuesIn(kIkSolvers),
                         [](const ::testing::TestParamInfo<IkSolver>& info) {
                           switch (info.param) {
                             case IkSolver::kAnalytic:
                               return std::string("Analytic");
                             case IkSolver::kGaNewton:
                               return std::string("GaNewton");
                             case IkSolver::kNewton:
                               return std::string("Newton");
                           }
                           return std::string("Unknown");
                         });

TEST(SolveIk, AnalyticPicksTheBranchNearestTheCurrentJoints) {
  const RobotModel model = RobotModel::Ur5e();
  std::mt19937 rng(5);
  for (int k = 0; k < 20; ++k) {
    const JointVector q_true = RandomJoints(rng, model);
    IkRequest request;
    request.solver = IkSolver::kAnalytic;
    request.q_current = q_true;
    const IkSolveResult r = SolveIk(model, ForwardKinematics(model, q_true), request);
    ASSERT_TRUE(r) << r.ik.reason;
    EXPECT_LT((r.ik.q - q_true).cwiseAbs().maxCoeff(), 1e-6) << r.ik.q.transpose();
  }
}

TEST(SolveIk, GaNewtonIsDeterministicForASeed) {
  const RobotModel model = RobotModel::Ur5();
  JointVector q;
  q << 0.3, -1.2, 1.4, -0.6, 1.1, 0.4;
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, q);
  IkRequest request;
  request.ga_newton.seed = 3;
  const IkSolveResult a = SolveIk(model, X_BT, request);
  const IkSolveResult b = SolveIk(model, X_BT, request);
  EXPECT_EQ(a.ik.q, b.ik.q);
  EXPECT_EQ(a.ik.ga_evaluations, b.ik.ga_evaluations);
  EXPECT_EQ(a.ik.newton_iterations, b.ik.newton_iterations);
}

TEST(SolveIk, UnreachablePoseIsAResultWithAReason) {
  const RobotModel model = RobotModel::Ur5();
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  X_BT.translation() << 2.0, 0.0, 0.3;
  for (const IkSolver solver : {IkSolver::kAnalytic, IkSolver::kGaNewton}) {
    IkRequest request;
    request.solver = solver;
    const IkSolveResult r = SolveIk(model, X_BT, request);
    EXPECT_FALSE(r.success()) << ToString(solver);
    EXPECT_EQ(r.ik.status, IkStatus::kUnreachable) << ToString(solver);
    EXPECT_FALSE(r.ik.reason.empty());
    EXPECT_FALSE(r.check.ok);
    EXPECT_GT(r.check.position_m, 1.0);
  }
}

TEST(SolveIk, ContractViolationsThrow) {
  const RobotModel model = RobotModel::Ur5();
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, JointVector::Constant(0.3));
  IkRequest request;
  request.q_current[5] = 9.0;  // beyond the UR5's [−π, π]
  const std::string msg = ErrorOf<std::invalid_argument>([&] { SolveIk(model, X_BT, request); });
  EXPECT_NE(msg.find("outside the ur5 joint limits"), std::string::npos) << msg;
  request.q_current[5] = NAN;
  EXPECT_THROW(SolveIk(model, X_BT, request), std::invalid_argument);
  request.q_current.setZero();
  Eigen::Isometry3d bad = X_BT;
  bad.translation().x() = INFINITY;
  EXPECT_THROW(SolveIk(model, bad, request), std::invalid_argument);
  request.tolerances.position_m = -1.0;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { SolveIk(model, X_BT, request); }).find("position_m"),
            std::string::npos);
  request = {};
  request.ga_newton.max_rounds = 0;
  EXPECT_THROW(SolveIk(model, X_BT, request), std::invalid_argument);
}

TEST(CheckIkSolution, AcceptsTheTruthAndRejectsAPerturbedQ) {
  const RobotModel model = RobotModel::Ur5();
  std::mt19937 rng(77);
  for (int k = 0; k < 50; ++k) {
    const JointVector q = RandomJoints(rng, model);
    const Eigen::Isometry3d X_BT = ForwardKinematics(model, q);
    const IkCheck exact = CheckIkSolution(model, X_BT, q);
    EXPECT_TRUE(exact) << q.transpose();
    EXPECT_LT(exact.position_m, 1e-12);
    EXPECT_LT(exact.orientation_rad, 1e-7);
    // The wrist joint turned by 0.2° leaves the position (nearly) alone but breaks a4 = 0.1°.
    JointVector q_wrist = q;
    q_wrist[5] += (q[5] > 0 ? -1 : 1) * DegToRad(0.2);
    const IkCheck wrist = CheckIkSolution(model, X_BT, q_wrist);
    EXPECT_FALSE(wrist);
    EXPECT_TRUE(wrist.within_limits);
    EXPECT_NEAR(wrist.orientation_rad, DegToRad(0.2), 1e-9);
    // The shoulder turned by 1e-3 rad moves the tool by well over a3 = 0.001 mm.
    JointVector q_shoulder = q;
    q_shoulder[0] += (q[0] > 0 ? -1 : 1) * 1e-3;
    const IkCheck shoulder = CheckIkSolution(model, X_BT, q_shoulder);
    EXPECT_FALSE(shoulder);
    EXPECT_GT(shoulder.position_m, 1e-6);
    // Looser tolerances accept it.
    IkTolerances loose;
    loose.position_m = 1e-2;
    loose.orientation_rad = DegToRad(1.0);
    EXPECT_TRUE(CheckIkSolution(model, X_BT, q_shoulder, loose));
  }
}

TEST(CheckIkSolution, RejectsAPoseReachedOutsideTheLimits) {
  const RobotModel model = RobotModel::Ur5();  // [−π, π] on every joint
  JointVector q;
  q << 0.3, -1.2, 1.4, -0.6, 1.1, 0.4;
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, q);
  JointVector q_turned = q;
  q_turned[0] += 2 * kPi;  // the same pose, a full turn past the upper limit
  const IkCheck c = CheckIkSolution(model, X_BT, q_turned);
  EXPECT_FALSE(c);
  EXPECT_FALSE(c.within_limits);
  EXPECT_LT(c.position_m, 1e-9);
  EXPECT_LT(c.orientation_rad, 1e-7);
  // A hair past a limit is within IkTolerances::joint_limit_rad (1e-9), more is not.
  JointVector q_edge = q;
  q_edge[5] = kPi + 1e-10;
  EXPECT_TRUE(CheckIkSolution(model, ForwardKinematics(model, q_edge), q_edge).within_limits);
  q_edge[5] = kPi + 1e-6;
  EXPECT_FALSE(CheckIkSolution(model, ForwardKinematics(model, q_edge), q_edge).within_limits);
}

TEST(CheckIkSolution, NonFiniteJointsFailWithInfiniteErrors) {
  const RobotModel model = RobotModel::Ur5();
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, JointVector::Zero());
  JointVector q = JointVector::Zero();
  q[2] = NAN;
  const IkCheck c = CheckIkSolution(model, X_BT, q);
  EXPECT_FALSE(c);
  EXPECT_FALSE(c.within_limits);
  EXPECT_TRUE(std::isinf(c.position_m));
  EXPECT_TRUE(std::isinf(c.orientation_rad));
  IkTolerances bad;
  bad.orientation_rad = -0.1;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] {
              CheckIkSolution(model, X_BT, JointVector::Zero(), bad);
            }).find("orientation_rad"),
            std::string::npos);
}

}  // namespace
}  // namespace graspkit
