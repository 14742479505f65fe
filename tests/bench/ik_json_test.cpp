// The JSON reports of `graspkit ik --json` and `graspkit bench ik --json` (bench/ik_bench.h).
// Times are never asserted (STYLE.md habit 5): only their presence.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "graspkit/core/kinematics/robot_model.h"
#include "ik_bench.h"

namespace graspkit::bench {
namespace {

TEST(IkBenchJson, HasTheParamsAndOneRowPerSolver) {
  IkBenchParams p;
  p.n = 4;
  p.seed = 3;
  p.solvers = {IkBenchSolver::kAnalytic, IkBenchSolver::kGaNewton};
  const nlohmann::json j = IkBenchJson(RunIkBench(p));
  EXPECT_EQ(j["n"], 4);
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["robot"], "ur5");
  EXPECT_TRUE(j["tolerance"].contains("position_m"));
  EXPECT_TRUE(j["tolerance"].contains("orientation_deg"));
  EXPECT_EQ(j["ga_newton"]["max_rounds"], p.max_rounds);
  EXPECT_FALSE(j.contains("plots"));
  ASSERT_EQ(j["solvers"].size(), 2u);
  EXPECT_EQ(j["solvers"][0]["name"], "analytic");
  EXPECT_EQ(j["solvers"][0]["success_rate"], 1.0);
  EXPECT_FALSE(j["solvers"][0].contains("rounds_mean"));
  EXPECT_EQ(j["solvers"][1]["name"], "ga-newton");
  EXPECT_TRUE(j["solvers"][1].contains("rounds_mean"));
  EXPECT_TRUE(j["solvers"][1].contains("median_ms"));
}

TEST(IkSolveJson, AnalyticListsTheBranchesTheOthersTheCounters) {
  const RobotModel model = RobotModel::Ur5();
  JointVector q;
  q << 0.3, -1.0, 1.2, -0.4, 1.1, 0.2;
  const Eigen::Isometry3d X_BT = ForwardKinematics(model, q);
  IkRequest request;
  request.solver = IkSolver::kAnalytic;
  const nlohmann::json a = IkSolveJson(model.name(), X_BT, SolveIk(model, X_BT, request));
  EXPECT_EQ(a["robot"], "ur5");
  EXPECT_EQ(a["solver"], "analytic");
  EXPECT_EQ(a["success"], true);
  EXPECT_EQ(a["status"], "success");
  EXPECT_EQ(a["q_rad"].size(), 6u);
  EXPECT_NEAR(a["pose"]["xyz_m"][0].get<double>(), X_BT.translation().x(), 1e-15);
  EXPECT_GE(a["solutions_rad"].size(), 1u);
  EXPECT_FALSE(a.contains("rounds"));
  EXPECT_TRUE(a.contains("time_ms"));

  request.solver = IkSolver::kNewton;
  request.q_current = q;  // Newton from the answer converges at once
  const nlohmann::json n = IkSolveJson(model.name(), X_BT, SolveIk(model, X_BT, request));
  EXPECT_EQ(n["solver"], "newton");
  EXPECT_EQ(n["success"], true);
  EXPECT_FALSE(n.contains("solutions_rad"));
  EXPECT_TRUE(n.contains("newton_iterations"));
  EXPECT_TRUE(n.contains("ga_generations"));
}

}  // namespace
}  // namespace graspkit::bench
