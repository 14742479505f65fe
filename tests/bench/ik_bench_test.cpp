// The IK bench harness (bench/ik_bench.h): what `graspkit bench ik` reports, without the CLI.
// Times are never asserted (STYLE.md habit 5): only their presence and what is deterministic.
#include "ik_bench.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include "error_of.h"

namespace graspkit::bench {
namespace {

using test::ErrorOf;

IkBenchParams Small(std::vector<IkBenchSolver> solvers, int n = 8) {
  IkBenchParams p;
  p.n = n;
  p.seed = 5;
  p.solvers = std::move(solvers);
  p.retime = false;
  return p;
}

TEST(IkBenchSolver, NamesRoundTripAndUnknownNamesThrow) {
  const std::vector<std::string> names = IkBenchSolverNames();
  ASSERT_EQ(names.size(), AllIkBenchSolvers().size());
  EXPECT_EQ(names, (std::vector<std::string>{"analytic", "ga-newton", "ga", "newton", "kdl-nr-jl",
                                             "kdl-nr-jl-restarts"}));
  for (const IkBenchSolver s : AllIkBenchSolvers()) EXPECT_EQ(ParseIkBenchSolver(ToString(s)), s);
  const std::string msg = ErrorOf<std::invalid_argument>([] { ParseIkBenchSolver("fast"); });
  EXPECT_NE(msg.find("\"fast\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("kdl-nr-jl-restarts"), std::string::npos) << msg;
  EXPECT_TRUE(NeedsKdl(IkBenchSolver::kKdlNrJl));
  EXPECT_FALSE(NeedsKdl(IkBenchSolver::kGa));
}

TEST(IkBench, InvalidParamsThrowNamingTheField) {
  IkBenchParams p = Small({IkBenchSolver::kAnalytic});
  p.n = 0;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { RunIkBench(p); }).find("n must be >= 1"), std::string::npos);
  p = Small({IkBenchSolver::kAnalytic});
  p.max_rounds = 0;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { RunIkBench(p); }).find("max_rounds"), std::string::npos);
  p = Small({IkBenchSolver::kAnalytic});
  p.kdl_budget_ms = 0;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { RunIkBench(p); }).find("kdl_budget_ms"), std::string::npos);
  p = Small({IkBenchSolver::kAnalytic});
  p.tabu_radius_rad = -1;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { RunIkBench(p); }).find("tabu_radius_rad"), std::string::npos);
  p = Small({IkBenchSolver::kAnalytic, IkBenchSolver::kGa});
  p.record_convergence = true;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { RunIkBench(p); }).find("ga and ga-newton"), std::string::npos);
  if (!HasKdl()) {
    p = Small({IkBenchSolver::kKdlNrJl});
    EXPECT_NE(ErrorOf<std::invalid_argument>([&] { RunIkBench(p); }).find("needs KDL"), std::string::npos);
  }
}

TEST(IkBench, DefaultSolversAreAllThatThisBuildHas) {
  IkBenchParams p = Small({}, 2);
  p.kdl_budget_ms = 0.5;
  const IkBenchResult r = RunIkBench(p);
  ASSERT_EQ(r.runs.size(), HasKdl() ? 6u : 4u);
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    EXPECT_EQ(r.runs[i].solver, AllIkBenchSolvers()[i]);
    EXPECT_EQ(r.params.solvers[i], AllIkBenchSolvers()[i]);
  }
}

TEST(IkBench, ClosedFormAndGaNewtonSolveEveryPose) {
  const IkBenchResult r =
      RunIkBench(Small({IkBenchSolver::kAnalytic, IkBenchSolver::kGaNewton, IkBenchSolver::kNewton}, 12));
  ASSERT_EQ(r.runs.size(), 3u);
  for (const IkSolverRun& run : r.runs) {
    ASSERT_EQ(run.trials.size(), 12u);
    EXPECT_EQ(run.retimed, 0);  // retime off
    for (const IkTrial& t : run.trials) EXPECT_GE(t.ms, 0.0);
    const IkSolverSummary s = Summarize(run);
    EXPECT_EQ(s.name, ToString(run.solver));
    EXPECT_LE(s.median_ms, s.max_ms);
    EXPECT_LE(s.mean_ms, s.max_ms);
    EXPECT_EQ(s.failures, static_cast<int>(std::lround((1.0 - s.success_rate) * 12)));
    if (run.solver == IkBenchSolver::kNewton) continue;  // local: may miss from q = 0
    EXPECT_EQ(s.success_rate, 1.0) << s.name;
    EXPECT_LE(s.max_position_error_m, r.tolerances.position_m);
    EXPECT_LE(s.max_orientation_error_rad, r.tolerances.orientation_rad);
  }
  const IkSolverSummary gn = Summarize(*r.Find(IkBenchSolver::kGaNewton));
  ASSERT_TRUE(gn.has_ga_newton);
  EXPECT_GE(gn.rounds_mean, 1.0);
  EXPECT_LE(gn.rounds_max, 30);
  EXPECT_GT(gn.ga_generations_per_round_mean, 0.0);
  EXPECT_FALSE(Summarize(*r.Find(IkBenchSolver::kAnalytic)).has_ga_newton);
  EXPECT_EQ(r.Find(IkBenchSolver::kGa), nullptr);
}

TEST(IkBench, TheSamePosesAndTrialSeedsGiveTheSameAnswers) {
  const IkBenchParams p = Small({IkBenchSolver::kGaNewton, IkBenchSolver::kGa}, 6);
  const IkBenchResult a = RunIkBench(p);
  const IkBenchResult b = RunIkBench(p);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t k = 0; k < a.runs.size(); ++k) {
    for (std::size_t i = 0; i < a.runs[k].trials.size(); ++i) {
      EXPECT_EQ(a.runs[k].trials[i].check.position_m, b.runs[k].trials[i].check.position_m);
      EXPECT_EQ(a.runs[k].trials[i].check.orientation_rad, b.runs[k].trials[i].check.orientation_rad);
    }
  }
  for (std::size_t i = 0; i < a.runs[0].ga_newton.size(); ++i) {
    EXPECT_EQ(a.runs[0].ga_newton[i].ga_evaluations, b.runs[0].ga_newton[i].ga_evaluations);
  }
}

TEST(IkBench, OneRoundFailsExactlyTheFirstHandOverFailures) {
  IkBenchParams p = Small({IkBenchSolver::kGaNewton}, 30);
  p.seed = 2;
  p.max_rounds = 1;
  const IkSolverSummary s = Summarize(RunIkBench(p).runs.at(0));
  EXPECT_EQ(s.rounds_max, 1);
  EXPECT_EQ(s.failures, s.first_handover_failures);
}

TEST(IkBench, ConvergenceDataAndPlotsForFigs10To13) {
  IkBenchParams p = Small({IkBenchSolver::kGa, IkBenchSolver::kGaNewton}, 5);
  EXPECT_THROW(MakeIkBenchPlots(RunIkBench(p)), std::invalid_argument);  // not recorded
  p.record_convergence = true;
  const IkBenchResult r = RunIkBench(p);
  ASSERT_EQ(r.convergence.ga_fitness.size(), 5u);
  for (const auto& f : r.convergence.ga_fitness) EXPECT_FALSE(f.empty());
  const IkResult& ex = r.convergence.ga_newton_example;
  EXPECT_GE(r.convergence.example_trial, 0);
  EXPECT_LT(r.convergence.example_trial, 5);
  EXPECT_EQ(ex.newton_errors.size(), static_cast<std::size_t>(ex.rounds + ex.newton_iterations));

  const IkBenchPlots plots = MakeIkBenchPlots(r);
  ASSERT_EQ(plots.data.size(), 4u);
  EXPECT_EQ(plots.data[0].first, "fig10_ga_fitness.dat");
  EXPECT_EQ(plots.data[1].first, "fig11_ga_newton_error.dat");
  EXPECT_EQ(plots.data[2].first, "fig12_errors.dat");
  EXPECT_EQ(plots.data[3].first, "fig13_time.dat");
  // Fig 11: one row per GA generation then one per Newton iterate, after the header.
  const std::string& fig11 = plots.data[1].second;
  EXPECT_EQ(static_cast<std::size_t>(std::count(fig11.begin(), fig11.end(), '\n')),
            1 + ex.fitness_per_generation.size() + ex.newton_errors.size());
  // Figs 12, 13: a header and one row per trial.
  EXPECT_EQ(std::count(plots.data[2].second.begin(), plots.data[2].second.end(), '\n'), 6);
  EXPECT_EQ(std::count(plots.data[3].second.begin(), plots.data[3].second.end(), '\n'), 6);
  EXPECT_EQ(plots.images.size(), 4u);
  for (const std::string& png : plots.images) {
    EXPECT_NE(plots.script.find("set output '" + png + "'"), std::string::npos) << png;
  }
  EXPECT_NE(plots.script.find("(ur5, 5 poses)"), std::string::npos);
}

TEST(IkBench, TheReportHasARowPerSolver) {
  const IkBenchResult r = RunIkBench(Small({IkBenchSolver::kAnalytic, IkBenchSolver::kGaNewton}, 3));
  const std::string text = FormatIkBenchReport(r);
  EXPECT_EQ(text.rfind("3 random reachable ur5 poses (seed 5)", 0), 0u) << text;
  EXPECT_NE(text.find("\nanalytic "), std::string::npos) << text;
  EXPECT_NE(text.find("\nga-newton "), std::string::npos) << text;
  EXPECT_NE(text.find("\nga-newton: "), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
}

}  // namespace
}  // namespace graspkit::bench
