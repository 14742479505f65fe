// graspkit-lab bench ik: the IK solvers compared on the same random reachable poses (paper Figs
// 10-13). The harness is graspkit_bench's (bench/ik_bench.h); this file parses flags and prints.
// The other benches: bench detect | train (graspkit-lab/cmd_bench.cpp), serve (cmd_bench_serve.cpp).
#include <algorithm>

#include "commands.h"
#include "ik_bench.h"

namespace graspkit::cli {
namespace {

struct BenchOptions {
  std::string robot = "ur5";
  bench::IkBenchParams params;
  std::vector<std::string> solvers;
  std::string plots;
  bool json = false;
};

void RunBenchIk(BenchOptions o) {
  bench::IkBenchParams& p = o.params;
  p.model = RobotModel::FromName(o.robot);
  for (const std::string& name : o.solvers) p.solvers.push_back(bench::ParseIkBenchSolver(name));
  p.record_convergence = !o.plots.empty();
  if (p.record_convergence && !o.solvers.empty() &&
      (std::find(o.solvers.begin(), o.solvers.end(), "ga") == o.solvers.end() ||
       std::find(o.solvers.begin(), o.solvers.end(), "ga-newton") == o.solvers.end())) {
    throw UsageError("--plots needs the ga and ga-newton solvers");
  }
  p.Validate();  // before the plot folder is made
  if (p.record_convergence)
    PrepareOutputFolder("--plots", o.plots);  // up front: a bad one fails before the bench

  const bench::IkBenchResult result = bench::RunIkBench(p);
  const std::vector<std::string> plot_files =
      p.record_convergence ? bench::WriteIkBenchPlots(result, o.plots) : std::vector<std::string>{};
  nlohmann::json j = bench::IkBenchJson(result);
  if (p.record_convergence) j["plots"] = plot_files;
  PrintReport(o.json, j, bench::FormatIkBenchReport(result) + WroteLines(plot_files));
}

void RegisterBenchIk(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "ik",
      "IK solvers on the same random reachable poses: analytic, ga-newton, ga (Fig 10), newton, kdl-nr-jl, "
      "kdl-nr-jl-restarts");
  auto o = std::make_shared<BenchOptions>();
  bench::IkBenchParams& p = o->params;
  cmd->add_option("--n", p.n, "Number of poses")->check(IntRange(1, 1000000))->capture_default_str();
  cmd->add_option("--seed", p.seed, "Seed of the poses and of the solvers")
      ->check(Seed())
      ->capture_default_str();
  cmd->add_option("--robot", o->robot, "Arm: ur5 or ur5e")->capture_default_str();
  cmd->add_option("--solvers", o->solvers, "Only these solvers (default all)")
      ->delimiter(',')
      ->check(CLI::IsMember(bench::IkBenchSolverNames()));
  cmd->add_option("--kdl-budget-ms", p.kdl_budget_ms, "Time budget per pose of kdl-nr-jl-restarts")
      ->check(Positive())
      ->capture_default_str();
  cmd->add_option("--max-rounds", p.max_rounds, "GA-Newton: at most this many GA hand-overs per pose")
      ->check(IntRange(1, 1000))
      ->capture_default_str();
  cmd->add_option("--tabu-radius", p.tabu_radius_rad,
                  "GA-Newton: tabu radius (rad, per joint) round a failed hand-over's end point; 0 = off")
      ->check(FiniteRange(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--plots", o->plots, "Write the paper's Figs 10-13 as PNG (gnuplot) into this folder");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag(
      "--no-retime", [o](std::int64_t) { o->params.retime = false; },
      "Keep the times of solves interrupted by the scheduler (by default they are timed again)");
  cmd->callback([o] { RunBenchIk(*o); });
}

}  // namespace

void RegisterBench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks that print a table (or JSON with --json)");
  bench->require_subcommand(1);
  RegisterBenchIk(*bench);
  RegisterBenchNets(*bench);  // detect, train
  RegisterBenchServe(*bench);
}

}  // namespace graspkit::cli
