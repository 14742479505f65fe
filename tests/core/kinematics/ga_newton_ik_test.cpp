#include "graspkit/core/kinematics/ga_newton_ik.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/kinematics/kinematics_test_util.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "graspkit/core/rotation.h"

namespace graspkit {
namespace {

using test::RandomJoints;
using test::WrappedDistance;

// Checks the solver's own claims against an independent forward kinematics.
void ExpectSolved(const RobotModel& model, const IkResult& r, const Eigen::Isometry3d& X_BT) {
  ASSERT_TRUE(r) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_TRUE(model.WithinLimits(r.q)) << r.q.transpose();
  const Eigen::Isometry3d X = ForwardKinematics(model, r.q);
  const Eigen::Vector3d dp = X.translation() - X_BT.translation();
  EXPECT_LT(dp.cwiseAbs().sum(), 1e-6);                                  // a3 = 0.001 mm, eq 17
  EXPECT_LT(RotationDistance(X.linear(), X_BT.linear()), DegToRad(0.1));  // a4 = 0.1°
  EXPECT_NEAR(r.error.position_l1_m, dp.cwiseAbs().sum(), 1e-15);
}

TEST(PoseError, ByHand) {
  Eigen::Isometry3d X_t = Eigen::Isometry3d::Identity();
  X_t.linear() = RotationFromRpy(0.1, 0.2, 0.3);
  Eigen::Isometry3d X = X_t;
  X.translation() += Eigen::Vector3d(0.001, -0.002, 0.002);
  PoseError e = ComputePoseError(X_t, X);
  EXPECT_NEAR(e.position_m, 0.003, 1e-15);
  EXPECT_NEAR(e.position_l1_m, 0.005, 1e-15);
  EXPECT_NEAR(e.orientation_rad, 0.0, 1e-12);
  EXPECT_NEAR(e.fitness, 1 + 4 + 4, 1e-9);  // mm²
  X = X_t;
  X.linear() = RotationFromRpy(0.1 + DegToRad(2), 0.2, 0.3 - DegToRad(1));
  e = ComputePoseError(X_t, X);
  EXPECT_NEAR(e.rpy_l1_rad, DegToRad(3), 1e-12);
  EXPECT_NEAR(e.fitness, 4 + 1, 1e-9);  // deg²
  EXPECT_GT(e.orientation_rad, DegToRad(1));
}

TEST(GaNewtonIk, ReachesTheToleranceOnSeededPoses) {
  const RobotModel model = RobotModel::Ur5();
  std::mt19937 rng(2024);
  GaWorkspace ws;
  for (int k = 0; k < 40; ++k) {
    const Eigen::Isometry3d X_BT = ForwardKinematics(model, RandomJoints(rng, model));
    GaNewtonParams params;
    params.seed = 100 + k;
    const IkResult r = GaNewtonIk(model, X_BT, params, &ws);
    ExpectSolved(model, r, X_BT);
    EXPECT_GE(r.rounds, 1);
    EXPECT_LE(r.ga_generations, params.max_rounds * params.ga.max_generations);
    ASSERT_FALSE(r.fitness_per_generation.empty());
    ASSERT_FALSE(r.newton_errors.empty());
    EXPECT_EQ(r.newton_errors.back().position_l1_m, r.error.position_l1_m);
    // One entry per round's seed and per accepted step; the step budgets hold.
    EXPECT_EQ(r.newton_errors.size(), static_cast<std::size_t>(r.rounds + r.newton_iterations));
    EXPECT_LE(r.newton_iterations, r.rounds * params.newton.max_iterations);
    EXPECT_LE(r.newton_rejected_steps, r.rounds * params.newton.max_rejected_steps);
    // Cross-check against the closed form: the answer is one of the analytic branches (to within
    // what the 0.1° orientation tolerance leaves free).
    double nearest = 1e9;
    for (const JointVector& q : AnalyticIk(model, X_BT)) nearest = std::min(nearest, WrappedDistance(q, r.q));
    EXPECT_LT(nearest, 0.01);
  }
}

TEST(GaNewtonIk, WorksWithAToolAndTheUr5e) {
  const RobotModel model =
      RobotModel::Ur5e().WithTool(Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 0.15)));
  std::mt19937 rng(9);
  for (int k = 0; k < 10; ++k) {
    const Eigen::Isometry3d X_BT = ForwardKinematics(model, RandomJoints(rng, model));
    GaNewtonParams params;
    params.seed = k;
    ExpectSolved(model, GaNewtonIk(model, X_BT, params), X_BT);
  }
}

TEST(GaNewtonIk, SameSeedSameAnswer) {
  const RobotModel model = RobotModel::Ur5();
  JointVector q;
  q << 0.5, -1.1, 1.4, -0.2, 0.8, -2.0;
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, q);
  GaNewtonParams params;
  params.seed = 77;
  const IkResult a = GaNewtonIk(model, X_BT, params);
  GaWorkspace ws;  // a reused workspace changes nothing
  GaNewtonIk(model, ForwardKinematics(model, JointVector::Constant(0.3)), params, &ws);
  const IkResult b = GaNewtonIk(model, X_BT, params, &ws);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.ga_evaluations, b.ga_evaluations);
  EXPECT_EQ(a.fitness_per_generation, b.fitness_per_generation);
}

TEST(GaNewtonIk, PaperHandOverPerGenerationAlsoConverges) {
  const RobotModel model = RobotModel::Ur5();
  std::mt19937 rng(31);
  for (int k = 0; k < 10; ++k) {
    const Eigen::Isometry3d X_BT = ForwardKinematics(model, RandomJoints(rng, model));
    GaNewtonParams params;
    params.seed = k;
    params.ga.early_handover = false;
    const IkResult r = GaNewtonIk(model, X_BT, params);
    ExpectSolved(model, r, X_BT);
    // Elitism: the best fitness of a round never gets worse.
    const std::size_t first_round = r.fitness_per_generation.size() / r.rounds;
    for (std::size_t g = 1; g < first_round && r.rounds == 1; ++g) {
      EXPECT_LE(r.fitness_per_generation[g], r.fitness_per_generation[g - 1]);
    }
  }
}

TEST(GaNewtonIk, FarTargetIsUnreachableWithAReason) {
  const RobotModel model = RobotModel::Ur5();
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  X_BT.translation() << 2.0, 0.0, 0.5;
  const IkResult r = GaNewtonIk(model, X_BT);
  EXPECT_FALSE(r);
  EXPECT_EQ(r.status, IkStatus::kUnreachable);
  EXPECT_NE(r.reason.find("unreachable"), std::string::npos) << r.reason;
  EXPECT_STREQ(ToString(r.status), "unreachable");
}

TEST(GaNewtonIk, TargetJustOutOfReachDoesNotConverge) {
  // 1.05 m out: within the loose reach bound (1.19 m) but beyond the arm (about 0.95 m).
  const RobotModel model = RobotModel::Ur5();
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  X_BT.translation() << 1.05, 0.0, 0.1;
  GaNewtonParams params;
  params.max_rounds = 2;
  const IkResult r = GaNewtonIk(model, X_BT, params);
  EXPECT_FALSE(r);
  EXPECT_EQ(r.status, IkStatus::kNotConverged);
  EXPECT_EQ(r.rounds, 2);
  EXPECT_NE(r.reason.find("not converged"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_GT(r.error.position_m, 0.05);
}

// Fig 11 plots newton_errors: rejected Levenberg-Marquardt steps leave the iterate unchanged,
// so they must neither appear there nor count as iterations.
TEST(GaNewtonIk, NewtonErrorsHoldAcceptedIteratesOnly) {
  const RobotModel model = RobotModel::Ur5();
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  X_BT.translation() << 1.05, 0.0, 0.1;  // out of reach: Newton stalls and rejects steps
  GaNewtonParams params;
  params.max_rounds = 3;
  const IkResult r = GaNewtonIk(model, X_BT, params);
  ASSERT_FALSE(r);
  EXPECT_GT(r.newton_rejected_steps, 0);
  EXPECT_LE(r.newton_rejected_steps, r.rounds * params.newton.max_rejected_steps);
  EXPECT_LE(r.newton_iterations, r.rounds * params.newton.max_iterations);
  ASSERT_EQ(r.newton_errors.size(), static_cast<std::size_t>(r.rounds + r.newton_iterations));
  for (std::size_t i = 1; i < r.newton_errors.size(); ++i) {
    const PoseError& a = r.newton_errors[i - 1];
    const PoseError& b = r.newton_errors[i];
    EXPECT_FALSE(a.position_m == b.position_m && a.orientation_rad == b.orientation_rad)
        << "iterate " << i << " repeats the one before";
  }
}

TEST(NewtonIk, EveryRejectedStepIsCountedApartAndTheBudgetStopsIt) {
  // From far away in a stretched pose the damping rule rejects steps; with a budget of one
  // rejected step the phase ends at the first.
  const RobotModel model = RobotModel::Ur5();
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  X_BT.translation() << 1.05, 0.0, 0.1;
  NewtonParams params;
  params.max_rejected_steps = 1;
  const IkResult r = NewtonIk(model, X_BT, JointVector::Zero(), params);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.newton_rejected_steps, 1);
  EXPECT_LT(r.newton_iterations, params.max_iterations);
  EXPECT_EQ(r.newton_errors.size(), static_cast<std::size_t>(1 + r.newton_iterations));
  params.max_rejected_steps = 0;
  EXPECT_THROW(NewtonIk(model, X_BT, JointVector::Zero(), params), std::invalid_argument);
}

TEST(GaNewtonIk, PoseOnlyReachableOutsideTheLimitsFails) {
  const RobotModel full = RobotModel::Ur5();
  JointVector lo = full.lower_limits(), hi = full.upper_limits();
  lo[0] = -0.2;
  hi[0] = 0.2;
  const RobotModel limited = full.WithLimits(lo, hi);
  JointVector q_true;
  q_true << 2.0, -1.0, 1.0, 0.5, 1.0, 0.0;
  const Eigen::Isometry3d X_BT = ForwardKinematics(full, q_true);
  GaNewtonParams params;
  params.max_rounds = 2;
  const IkResult r = GaNewtonIk(limited, X_BT, params);
  EXPECT_FALSE(r);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_TRUE(limited.WithinLimits(r.q));
}

TEST(GaIk, TheGaAloneImprovesButStallsAboveNewtonsPrecision) {
  const RobotModel model = RobotModel::Ur5();
  JointVector q;
  q << -0.7, -1.3, 1.9, 0.4, -1.2, 2.2;
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, q);
  GaOnlyParams params;
  params.seed = 3;
  params.ga.max_generations = 40;
  const IkResult r = GaIk(model, X_BT, params);
  EXPECT_LE(r.ga_generations, 40);
  EXPECT_EQ(r.newton_iterations, 0);
  EXPECT_TRUE(r.newton_errors.empty());
  ASSERT_GE(r.fitness_per_generation.size(), 2u);
  for (std::size_t g = 1; g < r.fitness_per_generation.size(); ++g) {
    EXPECT_LE(r.fitness_per_generation[g], r.fitness_per_generation[g - 1]);
  }
  EXPECT_LT(r.fitness_per_generation.back(), r.fitness_per_generation.front());
  if (!r) {
    EXPECT_NE(r.reason.find("not converged"), std::string::npos) << r.reason;
  }
}

TEST(NewtonIk, ConvergesFromANearbySeedAndReportsFailure) {
  const RobotModel model = RobotModel::Ur5();
  JointVector q;
  q << 0.2, -1.0, 1.5, -0.5, 1.0, 0.3;
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, q);
  const IkResult r = NewtonIk(model, X_BT, q + JointVector::Constant(0.1));
  ExpectSolved(model, r, X_BT);
  EXPECT_LT(WrappedDistance(r.q, q), 1e-5);
  EXPECT_LE(r.newton_iterations, 10);
  NewtonParams one_step;
  one_step.max_iterations = 1;
  const IkResult f = NewtonIk(model, X_BT, q + JointVector::Constant(1.0), one_step);
  EXPECT_FALSE(f);
  EXPECT_NE(f.reason.find("not converged"), std::string::npos) << f.reason;
  EXPECT_EQ(f.newton_errors.size(), 2u);
}

TEST(NewtonIk, ContractViolationsThrow) {
  const RobotModel model = RobotModel::Ur5();
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, JointVector::Zero());
  EXPECT_THROW(NewtonIk(model, X_BT, JointVector::Constant(4.0)), std::invalid_argument);
  EXPECT_THROW(NewtonIk(model, X_BT, JointVector::Constant(NAN)), std::invalid_argument);
  Eigen::Isometry3d bad = X_BT;
  bad.translation().y() = INFINITY;
  EXPECT_THROW(GaNewtonIk(model, bad), std::invalid_argument);
  GaNewtonParams params;
  params.ga.population_size = 2;
  try {
    GaNewtonIk(model, X_BT, params);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("population_size"), std::string::npos) << e.what();
  }
  params = {};
  params.newton.position_tolerance_m = 0;
  EXPECT_THROW(GaNewtonIk(model, X_BT, params), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit
