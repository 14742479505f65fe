#include "ik_bench.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/text.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "graspkit/core/rotation.h"
#include "graspkit/core/stats.h"
#include "graspkit/vision/gnuplot.h"
#ifdef GRASPKIT_HAS_KDL
#include "kdl_ik.h"
#endif

namespace graspkit::bench {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

constexpr int kMaxRetimes = 5;

// Times the scheduler has taken the CPU from this (single-threaded) process.
long InvoluntaryContextSwitches() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_nivcsw;
}

// Uniform in [0, 1) from the top 53 bits: the same stream on every platform.
double Uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

JointVector RandomJoints(const RobotModel& model, std::mt19937_64& rng) {
  JointVector q;
  for (int i = 0; i < 6; ++i) {
    q[i] = model.lower_limits()[i] + (model.upper_limits()[i] - model.lower_limits()[i]) * Uniform01(rng);
  }
  return q;
}

std::uint64_t TrialSeed(std::uint64_t seed, int trial) {
  return seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(trial);
}

bool Runs(const std::vector<IkBenchSolver>& solvers, IkBenchSolver s) {
  return std::find(solvers.begin(), solvers.end(), s) != solvers.end();
}


}  // namespace

const std::vector<IkBenchSolver>& AllIkBenchSolvers() {
  static const std::vector<IkBenchSolver> all = {IkBenchSolver::kAnalytic, IkBenchSolver::kGaNewton,
                                                 IkBenchSolver::kGa,       IkBenchSolver::kNewton,
                                                 IkBenchSolver::kKdlNrJl,  IkBenchSolver::kKdlNrJlRestarts};
  return all;
}

std::vector<std::string> IkBenchSolverNames() {
  std::vector<std::string> names;
  for (const IkBenchSolver s : AllIkBenchSolvers()) names.emplace_back(ToString(s));
  return names;
}

const char* ToString(IkBenchSolver solver) {
  switch (solver) {
    case IkBenchSolver::kAnalytic:
      return "analytic";
    case IkBenchSolver::kGaNewton:
      return "ga-newton";
    case IkBenchSolver::kGa:
      return "ga";
    case IkBenchSolver::kNewton:
      return "newton";
    case IkBenchSolver::kKdlNrJl:
      return "kdl-nr-jl";
    case IkBenchSolver::kKdlNrJlRestarts:
      return "kdl-nr-jl-restarts";
  }
  return "unknown";
}

IkBenchSolver ParseIkBenchSolver(const std::string& name) {
  for (const IkBenchSolver s : AllIkBenchSolvers()) {
    if (name == ToString(s)) return s;
  }
  throw std::invalid_argument(
      "unknown bench IK solver \"" + name +
      "\": expected analytic, ga-newton, ga, newton, kdl-nr-jl or kdl-nr-jl-restarts");
}

bool NeedsKdl(IkBenchSolver solver) {
  return solver == IkBenchSolver::kKdlNrJl || solver == IkBenchSolver::kKdlNrJlRestarts;
}

bool HasKdl() {
#ifdef GRASPKIT_HAS_KDL
  return true;
#else
  return false;
#endif
}

void IkBenchParams::Validate() const {
  GRASPKIT_CHECK_ARG(n >= 1, "IkBenchParams::n must be >= 1, got ", n);
  GRASPKIT_CHECK_ARG(kdl_budget_ms > 0.0, "IkBenchParams::kdl_budget_ms must be > 0, got ", kdl_budget_ms);
  GRASPKIT_CHECK_ARG(max_rounds >= 1, "IkBenchParams::max_rounds must be >= 1, got ", max_rounds);
  GRASPKIT_CHECK_ARG(tabu_radius_rad >= 0.0, "IkBenchParams::tabu_radius_rad must be >= 0, got ",
                     tabu_radius_rad);
  for (const IkBenchSolver s : solvers) {
    GRASPKIT_CHECK_ARG(!NeedsKdl(s) || HasKdl(), "solver ", ToString(s),
                       " needs KDL, which this build lacks");
  }
  if (record_convergence && !solvers.empty()) {
    GRASPKIT_CHECK_ARG(Runs(solvers, IkBenchSolver::kGa) && Runs(solvers, IkBenchSolver::kGaNewton),
                       "the convergence data (record_convergence) needs the ga and ga-newton solvers");
  }
}

const IkSolverRun* IkBenchResult::Find(IkBenchSolver solver) const {
  for (const IkSolverRun& run : runs) {
    if (run.solver == solver) return &run;
  }
  return nullptr;
}

IkSolverSummary Summarize(const IkSolverRun& run) {
  GRASPKIT_CHECK_ARG(!run.trials.empty(), "a summary needs at least one trial of ", ToString(run.solver));
  IkSolverSummary s;
  s.name = ToString(run.solver);
  std::vector<double> ms;
  int ok = 0;
  for (const IkTrial& t : run.trials) {
    ms.push_back(t.ms);
    s.max_position_error_m = std::max(s.max_position_error_m, t.check.position_m);
    s.max_orientation_error_rad = std::max(s.max_orientation_error_rad, t.check.orientation_rad);
    ok += t.check.ok;
  }
  const SampleSummary times = graspkit::Summarize(ms);
  s.success_rate = static_cast<double>(ok) / run.trials.size();
  s.failures = static_cast<int>(run.trials.size()) - ok;
  s.mean_ms = times.mean;
  s.median_ms = times.median;
  s.p95_ms = times.p95;
  s.max_ms = times.max;
  s.retimed_trials = run.retimed;
  if (!run.ga_newton.empty()) {
    s.has_ga_newton = true;
    double rounds = 0, generations = 0, evaluations = 0, iterations = 0, rejected = 0;
    for (const GaNewtonTrialStats& g : run.ga_newton) {
      s.first_handover_failures += g.rounds > 1 || !g.success;
      s.rounds_max = std::max(s.rounds_max, g.rounds);
      rounds += g.rounds;
      generations += g.ga_generations;
      evaluations += g.ga_evaluations;
      iterations += g.newton_iterations;
      rejected += g.newton_rejected_steps;
    }
    s.rounds_mean = rounds / static_cast<double>(run.ga_newton.size());
    s.ga_generations_per_round_mean = generations / rounds;
    s.ga_evaluations_per_round_mean = evaluations / rounds;
    s.newton_iterations_per_round_mean = iterations / rounds;
    s.newton_rejected_steps_per_round_mean = rejected / rounds;
  }
  return s;
}

IkBenchResult RunIkBench(IkBenchParams params) {
  if (params.solvers.empty()) {
    for (const IkBenchSolver s : AllIkBenchSolvers()) {
      if (!NeedsKdl(s) || HasKdl()) params.solvers.push_back(s);
    }
  }
  params.Validate();
  const RobotModel& model = params.model;
  const int n = params.n;
  const bool record = params.record_convergence;

  IkBenchResult result;
  IkConvergence& conv = result.convergence;
  if (record) conv.ga_fitness.resize(n);

  // The same poses for every solver: FK of uniform random joints within the limits.
  std::mt19937_64 rng(params.seed);
  std::vector<Eigen::Isometry3d> poses(n);
  for (auto& X : poses) X = ForwardKinematics(model, RandomJoints(model, rng));

  GaWorkspace workspace;
#ifdef GRASPKIT_HAS_KDL
  KdlIk kdl(model);
#endif
  std::vector<GaNewtonTrialStats> ga_newton_stats;
  for (const IkBenchSolver solver : params.solvers) {
    std::function<JointVector(int, const Eigen::Isometry3d&)> solve;
    switch (solver) {
      case IkBenchSolver::kAnalytic:
        solve = [&](int, const Eigen::Isometry3d& X) {
          return NearestAnalyticIk(model, X, JointVector::Zero()).value_or(JointVector::Constant(NAN));
        };
        break;
      case IkBenchSolver::kGaNewton:
        ga_newton_stats.assign(n, GaNewtonTrialStats{});
        solve = [&](int i, const Eigen::Isometry3d& X) {
          GaNewtonParams gn;
          gn.seed = TrialSeed(params.seed, i);
          gn.max_rounds = params.max_rounds;
          gn.tabu_radius_rad = params.tabu_radius_rad;
          IkResult r = GaNewtonIk(model, X, gn, &workspace);
          GaNewtonTrialStats& stats = ga_newton_stats[i];
          stats.rounds = r.rounds;
          stats.ga_generations = r.ga_generations;
          stats.ga_evaluations = r.ga_evaluations;
          stats.newton_iterations = r.newton_iterations;
          stats.newton_rejected_steps = r.newton_rejected_steps;
          stats.success = static_cast<bool>(r);
          if (record && (i == 0 || (conv.ga_newton_example.rounds != 1 && r.rounds == 1))) {
            conv.example_trial = i;
            conv.ga_newton_example = r;
          }
          return r.q;
        };
        break;
      case IkBenchSolver::kGa:
        solve = [&](int i, const Eigen::Isometry3d& X) {
          GaOnlyParams ga;
          ga.seed = TrialSeed(params.seed, i);
          IkResult r = GaIk(model, X, ga, &workspace);
          if (record) conv.ga_fitness[i] = std::move(r.fitness_per_generation);
          return r.q;
        };
        break;
      case IkBenchSolver::kNewton:
        solve = [&](int, const Eigen::Isometry3d& X) { return NewtonIk(model, X, JointVector::Zero()).q; };
        break;
      case IkBenchSolver::kKdlNrJl:
#ifdef GRASPKIT_HAS_KDL
        solve = [&](int, const Eigen::Isometry3d& X) {
          JointVector q;
          kdl.Solve(X, JointVector::Zero(), &q);
          return q;
        };
#endif
        break;
      case IkBenchSolver::kKdlNrJlRestarts:
#ifdef GRASPKIT_HAS_KDL
        // From the zero seed, then from random seeds within the limits until the pose is reached
        // or the time budget is spent. The seeds depend on the trial only, so a solve timed
        // again repeats the same attempts.
        solve = [&](int i, const Eigen::Isometry3d& X) {
          std::mt19937_64 restart_rng(TrialSeed(params.seed ^ 0x5deece66dULL, i));
          const auto t0 = Clock::now();
          JointVector q;
          JointVector seed = JointVector::Zero();
          while (true) {
            if (kdl.Solve(X, seed, &q) && CheckIkSolution(model, X, q, result.tolerances).ok) break;
            if (MillisecondsSince(t0) >= params.kdl_budget_ms) break;
            seed = RandomJoints(model, restart_rng);
          }
          return q;
        };
#endif
        break;
    }
    GRASPKIT_CHECK_ARG(static_cast<bool>(solve), "solver ", ToString(solver),
                       " needs KDL, which this build lacks");

    IkSolverRun run;
    run.solver = solver;
    run.trials.reserve(n);
    solve(0, poses[0]);  // untimed warm-up: caches, lazy binding
    for (int i = 0; i < n; ++i) {
      IkTrial t;
      JointVector q;
      // A solve during which the scheduler gave the core to another process (a 4 ms tick on a
      // shared machine) is timed again, at most kMaxRetimes times; every solver is
      // deterministic given its trial, so the answer is the same (kdl-nr-jl-restarts may fit
      // more attempts into its budget undisturbed).
      for (int attempt = 0;; ++attempt) {
        const long switches = params.retime ? InvoluntaryContextSwitches() : 0;
        const auto t0 = Clock::now();
        q = solve(i, poses[i]);
        t.ms = MillisecondsSince(t0);
        if (!params.retime || InvoluntaryContextSwitches() == switches || attempt == kMaxRetimes) break;
        ++run.retimed;
      }
      t.check = CheckIkSolution(model, poses[i], q, result.tolerances);
      run.trials.push_back(t);
    }
    if (solver == IkBenchSolver::kGaNewton) run.ga_newton = ga_newton_stats;
    result.runs.push_back(std::move(run));
  }
  result.params = std::move(params);
  return result;
}

std::string FormatIkBenchReport(const IkBenchResult& result) {
  const IkBenchParams& p = result.params;
  const IkTolerances& tol = result.tolerances;
  std::vector<IkSolverSummary> summaries;
  for (const IkSolverRun& run : result.runs) summaries.push_back(Summarize(run));
  std::string out;
  Appendf(&out,
          "%d random reachable %s poses (seed %llu), success = within %.3g mm / %.3g deg and the limits\n",
          p.n, p.model.name().c_str(), static_cast<unsigned long long>(p.seed), tol.position_m * 1e3,
          RadToDeg(tol.orientation_rad));
  Appendf(&out, "%-20s %8s %10s %10s %10s %10s %12s %12s %8s\n", "solver", "success", "mean ms", "median ms",
          "p95 ms", "max ms", "max pos m", "max ori deg", "retimed");
  for (const IkSolverSummary& s : summaries) {
    Appendf(&out, "%-20s %8.4f %10.4f %10.4f %10.4f %10.4f %12.3g %12.3g %8d\n", s.name.c_str(),
            s.success_rate, s.mean_ms, s.median_ms, s.p95_ms, s.max_ms, s.max_position_error_m,
            RadToDeg(s.max_orientation_error_rad), s.retimed_trials);
  }
  for (const IkSolverSummary& s : summaries) {
    if (!s.has_ga_newton) continue;
    Appendf(&out,
            "ga-newton: %d of %d first hand-overs failed (max_rounds %d, tabu %.3g rad); rounds mean %.3f, "
            "max %d; per round %.2f GA generations, %.2f Newton steps, %.2f rejected\n",
            s.first_handover_failures, p.n, p.max_rounds, p.tabu_radius_rad, s.rounds_mean, s.rounds_max,
            s.ga_generations_per_round_mean, s.newton_iterations_per_round_mean,
            s.newton_rejected_steps_per_round_mean);
  }
  Appendf(&out, "(wall-clock time per solve on one thread; %s compare solvers within one run)\n",
          p.retime ? "solves interrupted by the scheduler were timed again;" : "");
  return out;
}

IkBenchPlots MakeIkBenchPlots(const IkBenchResult& result) {
  const IkConvergence& d = result.convergence;
  const IkSolverRun* ga_newton = result.Find(IkBenchSolver::kGaNewton);
  GRASPKIT_CHECK_ARG(result.params.record_convergence && ga_newton != nullptr &&
                         result.Find(IkBenchSolver::kGa) != nullptr && !d.ga_fitness.empty(),
                     "the plots need a bench result with convergence data and the ga and ga-newton runs");
  const int n = result.params.n;
  IkBenchPlots plots;
  // Fig 10: the GA's best fitness per generation, trial 0 and the median over all trials.
  {
    std::ostringstream os;
    os << "# generation  best_fitness_trial0  median_best_fitness (mm^2 + deg^2, eq 14)\n";
    std::size_t gens = 0;
    for (const auto& f : d.ga_fitness) gens = std::max(gens, f.size());
    for (std::size_t g = 0; g < gens; ++g) {
      std::vector<double> at;
      for (const auto& f : d.ga_fitness) at.push_back(g < f.size() ? f[g] : f.back());
      const auto& first = d.ga_fitness.front();
      os << g << ' ' << (g < first.size() ? first[g] : first.back()) << ' ' << Median(at) << '\n';
    }
    plots.data.emplace_back("fig10_ga_fitness.dat", os.str());
  }
  // Fig 11: GA–Newton on the first trial solved in one hand-over, the GA's generations then the
  // Newton iterates (accepted steps only), in the same fitness (eq 14).
  const IkResult& r = d.ga_newton_example;
  {
    std::ostringstream os;
    os << "# iteration  fitness (mm^2 + deg^2, eq 14)  phase (0 = GA generation, 1 = Newton iterate)\n";
    int it = 0;
    for (const double f : r.fitness_per_generation) os << it++ << ' ' << std::max(f, 1e-30) << " 0\n";
    for (const PoseError& e : r.newton_errors) os << it++ << ' ' << std::max(e.fitness, 1e-30) << " 1\n";
    plots.data.emplace_back("fig11_ga_newton_error.dat", os.str());
  }
  // Figs 12, 13: every GA–Newton trial.
  {
    std::ostringstream err, time;
    err << "# trial  position_error_mm  orientation_error_deg\n";
    time << "# trial  time_ms\n";
    for (std::size_t i = 0; i < ga_newton->trials.size(); ++i) {
      const IkTrial& t = ga_newton->trials[i];
      err << i + 1 << ' ' << t.check.position_m * 1e3 << ' ' << RadToDeg(t.check.orientation_rad) << '\n';
      time << i + 1 << ' ' << t.ms << '\n';
    }
    plots.data.emplace_back("fig12_errors.dat", err.str());
    plots.data.emplace_back("fig13_time.dat", time.str());
  }
  const double mean_ms = Summarize(*ga_newton).mean_ms;
  std::ostringstream gp;
  gp << "# gnuplot script written by `graspkit bench ik --plots` (" << result.params.model.name() << ", " << n
     << " poses)\n"
     << "set terminal pngcairo size 900,560 font 'Sans,11'\n"
     << "set grid\nset key top right\n"
     << "set output 'fig10_ga_fitness.png'\n"
     << "set title 'Fig 10: GA alone, best fitness per generation'\n"
     << "set xlabel 'generation'\nset ylabel 'fitness error_1 (mm^2 + deg^2, eq 14)'\nset logscale y\n"
     << "plot 'fig10_ga_fitness.dat' using 1:2 with linespoints lw 2 pt 7 ps 0.5 title 'pose 1', \\\n"
     << "     '' using 1:3 with lines lw 2 dt 2 title 'median over " << n << " poses'\n"
     << "set output 'fig11_ga_newton_error.png'\n"
     << "set title 'Fig 11: GA-Newton, error per iteration (pose " << d.example_trial + 1 << ")'\n"
     << "set xlabel 'iteration (GA generations, then Newton iterates)'\n"
     << "set arrow 1 from " << r.fitness_per_generation.size() - 0.5 << ", graph 0 to "
     << r.fitness_per_generation.size() - 0.5 << ", graph 1 nohead dt 3\n"
     << "plot 'fig11_ga_newton_error.dat' using 1:($3 == 0 ? $2 : 1/0) with linespoints lw 2 pt 7 title "
        "'GA', \\\n"
     << "     '' using 1:($3 == 1 ? $2 : 1/0) with linespoints lw 2 pt 5 title 'Newton'\n"
     << "unset arrow 1\nunset logscale y\n"
     << "set output 'fig12_errors.png'\n"
     << "set multiplot layout 2,1 title 'Fig 12: GA-Newton errors over " << n << " trials'\n"
     << "set offsets 0, 0, graph 0.15, 0\n"
     << "set title ''\nset xlabel 'trial'\nset ylabel 'position error (mm)'\nset yrange [0:*]\n"
     << "plot 'fig12_errors.dat' using 1:2 with points pt 7 ps 0.4 notitle, 0.001 with lines dt 2 title "
        "'0.001 mm'\n"
     << "set ylabel 'orientation error (deg)'\nset yrange [0:*]\n"
     << "plot 'fig12_errors.dat' using 1:3 with points pt 7 ps 0.4 notitle, 0.1 with lines dt 2 title '0.1 "
        "deg'\n"
     << "unset multiplot\nset offsets 0, 0, 0, 0\nset autoscale y\n"
     << "set output 'fig13_time.png'\n"
     << "set title 'Fig 13: GA-Newton time per solve over " << n << " trials'\n"
     << "set xlabel 'trial'\nset ylabel 'time (ms)'\nset yrange [0:*]\n"
     << "plot 'fig13_time.dat' using 1:2 with points pt 7 ps 0.4 title 'one solve', " << mean_ms
     << " with lines lw 2 title sprintf('mean %.3f ms', " << mean_ms << ")\n";
  plots.script = gp.str();
  plots.images = {"fig10_ga_fitness.png", "fig11_ga_newton_error.png", "fig12_errors.png", "fig13_time.png"};
  return plots;
}

std::vector<std::string> WriteIkBenchPlots(const IkBenchResult& result, const std::filesystem::path& dir) {
  const IkBenchPlots plots = MakeIkBenchPlots(result);
  GnuplotJob job{plots.script, plots.data, {}};
  std::vector<std::string> files;
  for (const std::string& f : plots.images) {
    job.outputs.emplace_back(f, dir / f);
    files.push_back((dir / f).string());
  }
  RunGnuplot(job);
  for (const auto& [name, contents] : job.inputs) WriteFileAtomic(dir / name, contents);
  WriteFileAtomic(dir / "plots.gp", job.script);
  return files;
}

nlohmann::json IkSolverSummaryJson(const IkSolverSummary& s) {
  nlohmann::json j = {{"name", s.name},
                      {"success_rate", s.success_rate},
                      {"failures", s.failures},
                      {"mean_ms", s.mean_ms},
                      {"median_ms", s.median_ms},
                      {"p95_ms", s.p95_ms},
                      {"max_ms", s.max_ms},
                      {"max_position_error_m", s.max_position_error_m},
                      {"max_orientation_error_deg", RadToDeg(s.max_orientation_error_rad)},
                      {"retimed_trials", s.retimed_trials}};
  if (s.has_ga_newton) {
    j["first_handover_failures"] = s.first_handover_failures;
    j["rounds_mean"] = s.rounds_mean;
    j["rounds_max"] = s.rounds_max;
    j["ga_generations_per_round_mean"] = s.ga_generations_per_round_mean;
    j["ga_evaluations_per_round_mean"] = s.ga_evaluations_per_round_mean;
    j["newton_iterations_per_round_mean"] = s.newton_iterations_per_round_mean;
    j["newton_rejected_steps_per_round_mean"] = s.newton_rejected_steps_per_round_mean;
  }
  return j;
}

nlohmann::json IkBenchJson(const IkBenchResult& result) {
  const IkBenchParams& p = result.params;
  const IkTolerances& tol = result.tolerances;
  nlohmann::json solvers = nlohmann::json::array();
  for (const IkSolverRun& run : result.runs) solvers.push_back(IkSolverSummaryJson(Summarize(run)));
  return {{"n", p.n},
          {"seed", p.seed},
          {"robot", p.model.name()},
          {"tolerance", {{"position_m", tol.position_m}, {"orientation_deg", RadToDeg(tol.orientation_rad)}}},
          {"kdl_budget_ms", p.kdl_budget_ms},
          {"ga_newton", {{"max_rounds", p.max_rounds}, {"tabu_radius_rad", p.tabu_radius_rad}}},
          {"solvers", solvers}};
}

nlohmann::json IkSolveJson(const std::string& robot, const Eigen::Isometry3d& X_BT,
                           const IkSolveResult& solve) {
  const auto joints = [](const JointVector& q) { return std::vector<double>(q.data(), q.data() + 6); };
  const IkResult& ik = solve.ik;
  const Eigen::Vector3d p_BTo = X_BT.translation();
  const Eigen::Vector3d rpy = RpyFromRotation(X_BT.linear());
  nlohmann::json j = {
      {"robot", robot},
      {"solver", ToString(solve.solver)},
      {"pose", {{"xyz_m", {p_BTo.x(), p_BTo.y(), p_BTo.z()}}, {"rpy_rad", {rpy.x(), rpy.y(), rpy.z()}}}},
      {"success", solve.success()},
      {"status", ToString(ik.status)},
      {"reason", ik.reason},
      {"q_rad", joints(ik.q)},
      {"position_error_m", solve.check.position_m},
      {"orientation_error_deg", RadToDeg(solve.check.orientation_rad)},
      {"time_ms", solve.time_ms}};
  if (solve.solver == IkSolver::kAnalytic) {
    nlohmann::json all = nlohmann::json::array();
    for (const JointVector& q : solve.branches) all.push_back(joints(q));
    j["solutions_rad"] = all;
  } else {
    j["ga_generations"] = ik.ga_generations;
    j["ga_evaluations"] = ik.ga_evaluations;
    j["newton_iterations"] = ik.newton_iterations;
    j["newton_rejected_steps"] = ik.newton_rejected_steps;
    j["rounds"] = ik.rounds;
  }
  return j;
}

std::string FormatIkSolveReport(const std::string& robot, const IkSolveResult& s) {
  const IkResult& result = s.ik;
  const bool ok = s.success();
  std::string out;
  Appendf(&out, "robot %s, solver %s: %s\n", robot.c_str(), ToString(s.solver), ok ? "success" : "failed");
  const char* label = ok ? "q" : "best q";
  Appendf(&out, "%-6s (rad)", label);
  for (int i = 0; i < 6; ++i) Appendf(&out, " %9.5f", result.q[i]);
  Appendf(&out, "\n%-6s (deg)", label);
  for (int i = 0; i < 6; ++i) Appendf(&out, " %9.3f", RadToDeg(result.q[i]));
  Appendf(&out, "\nerror        position %.3g m, orientation %.3g deg\n", s.check.position_m,
          RadToDeg(s.check.orientation_rad));
  if (s.solver == IkSolver::kAnalytic) {
    Appendf(&out, "branches     %zu within the limits (the one nearest the current joints is shown)\n",
            s.branches.size());
  } else if (s.solver == IkSolver::kNewton) {
    Appendf(&out, "iterations   %d Newton steps (%d more rejected)\n", result.newton_iterations,
            result.newton_rejected_steps);
  } else {
    Appendf(&out,
            "iterations   %d GA generations (%d fitness evaluations), %d Newton steps (%d more rejected), "
            "%d hand-over(s)\n",
            result.ga_generations, result.ga_evaluations, result.newton_iterations,
            result.newton_rejected_steps, result.rounds);
  }
  Appendf(&out, "time         %.3f ms\n", s.time_ms);
  return out;
}

}  // namespace graspkit::bench
