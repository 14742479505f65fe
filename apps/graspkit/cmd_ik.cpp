// graspkit ik / graspkit bench ik: UR joint angles for a tool pose (SPEC §6, paper §3.3), and
// the solvers compared on random reachable poses. The solving lives in graspkit::core
// (kinematics/ik_solve.h), the bench harness in graspkit_bench (bench/ik_bench.h); this file
// parses flags, calls them and prints.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "commands.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/ik_solve.h"
#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/core/rotation.h"
#include "ik_bench.h"

namespace graspkit::cli {
namespace {

Eigen::Isometry3d ParsePose(const std::string& text, bool degrees) {
  const std::vector<double> v = ParseNumbers(
      text, "--pose", 6, degrees ? "\"x y z roll pitch yaw\" (m, deg)" : "\"x y z roll pitch yaw\" (m, rad)");
  const double k = degrees ? kPi / 180.0 : 1.0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << v[0], v[1], v[2];
  X.linear() = RotationFromRpy(k * v[3], k * v[4], k * v[5]);
  return X;
}

// ---------------------------------------------------------------------------------------------
// graspkit ik

struct IkOptions {
  std::string robot = "ur5";
  std::string pose;
  std::string solver = "ga-newton";
  std::string current;
  std::uint64_t seed = 1;
  bool degrees = false;
  bool json = false;
};

void RunIk(const IkOptions& o) {
  const RobotModel model = RobotModel::FromName(o.robot);
  const Eigen::Isometry3d X_BT = ParsePose(o.pose, o.degrees);
  IkRequest request;
  request.solver = ParseIkSolver(o.solver);
  request.ga_newton.seed = o.seed;
  if (!o.current.empty()) {
    const std::vector<double> v = ParseNumbers(o.current, "--current", 6, "\"q1 ... q6\" (rad)");
    request.q_current = Eigen::Map<const JointVector>(v.data());
    if (!model.WithinLimits(request.q_current)) {
      throw UsageError("--current joints lie outside the " + model.name() + " joint limits: \"" + o.current +
                       "\"");
    }
  }
  const IkSolveResult s = SolveIk(model, X_BT, request);
  const IkResult& result = s.ik;
  const bool ok = s.success();

  if (o.json) {
    PrintJson(bench::IkSolveJson(model.name(), X_BT, s));
  } else {
    std::printf("%s", bench::FormatIkSolveReport(model.name(), s).c_str());
  }
  if (!ok) {
    throw std::runtime_error(
        "no IK solution for --pose \"" + o.pose + "\": " +
        (result.reason.empty() ? "the answer misses the 0.001 mm / 0.1 deg tolerance" : result.reason));
  }
}

// ---------------------------------------------------------------------------------------------
// graspkit bench ik

struct BenchOptions {
  std::string robot = "ur5";
  bench::IkBenchParams params;
  std::vector<std::string> solvers;
  std::string plots;
  bool json = false;
};

// Draws Figs 10-13 with gnuplot in a scratch folder; on success moves the PNGs into `dir` and
// writes the .dat files and the script (plots.gp) there too, so that `cd DIR && gnuplot
// plots.gp` redraws them. On failure nothing in `dir` is touched. Returns the PNG paths.
std::vector<std::string> WritePlots(const std::filesystem::path& dir, const bench::IkBenchResult& result) {
  const bench::IkBenchPlots plots = bench::MakeIkBenchPlots(result);
  GnuplotJob job{plots.script, plots.data, {}};
  std::vector<std::string> files;
  for (const std::string& f : plots.images) {
    job.outputs.emplace_back(f, dir / f);
    files.push_back((dir / f).string());
  }
  RunGnuplot(job);
  for (const auto& [name, contents] : job.inputs) WriteTextFileAtomic(dir / name, contents);
  WriteTextFileAtomic(dir / "plots.gp", job.script);
  return files;
}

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
  if (p.record_convergence) PrepareOutputFolder("--plots", o.plots);  // up front: a bad one fails before the bench

  const bench::IkBenchResult result = bench::RunIkBench(p);
  const std::vector<std::string> plot_files =
      p.record_convergence ? WritePlots(o.plots, result) : std::vector<std::string>{};
  if (o.json) {
    nlohmann::json j = bench::IkBenchJson(result);
    if (p.record_convergence) j["plots"] = plot_files;
    PrintJson(j);
    return;
  }
  std::fputs(bench::FormatIkBenchReport(result).c_str(), stdout);
  for (const std::string& f : plot_files) std::printf("wrote %s\n", f.c_str());
}

}  // namespace

void RegisterKinematics(CLI::App& app) {
  auto* cmd = app.add_subcommand("ik",
                                 "Joint angles that put the tool at a pose: the closed form, the paper's "
                                 "GA-Newton (section 3.3) or plain Newton");
  auto o = std::make_shared<IkOptions>();
  cmd->add_option("--robot", o->robot, "Arm: ur5 (the paper's) or ur5e")->capture_default_str();
  cmd->add_option(
         "--pose", o->pose,
         "\"x y z roll pitch yaw\": tool position in the base frame (m) and fixed-axis X-Y-Z angles, "
         "R = Rz(yaw) Ry(pitch) Rx(roll), in radians (degrees with --degrees)")
      ->required();
  cmd->add_flag("--degrees", o->degrees, "Read roll, pitch, yaw in degrees");
  cmd->add_option("--solver", o->solver, "analytic, ga-newton (the paper's) or newton")
      ->check(CLI::IsMember({"analytic", "ga-newton", "newton"}))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed of the GA")->check(Seed())->capture_default_str();
  cmd->add_option("--current", o->current,
                  "\"q1 ... q6\" (rad): current joints; the analytic branch nearest them, Newton's seed "
                  "(default all 0)");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] { RunIk(*o); });
}

void RegisterBenchIk(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "ik",
      "IK solvers on the same random reachable poses: analytic, ga-newton, ga (Fig 10), newton, kdl-nr-jl, "
      "kdl-nr-jl-restarts");
  auto o = std::make_shared<BenchOptions>();
  bench::IkBenchParams& p = o->params;
  cmd->add_option("--n", p.n, "Number of poses")->check(IntRange(1, 1000000))->capture_default_str();
  cmd->add_option("--seed", p.seed, "Seed of the poses and of the solvers")->check(Seed())->capture_default_str();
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

}  // namespace graspkit::cli
