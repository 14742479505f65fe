// graspkit ik / graspkit bench ik: UR joint angles for a tool pose (SPEC §6, paper §3.3), and
// the solvers compared on random reachable poses (closed form, the paper's GA–Newton, the GA
// alone, plain Newton, KDL's NR_JL with and without restarts).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>

#include <sys/resource.h>

#include "commands.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "graspkit/core/kinematics/ga_newton_ik.h"
#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/core/rotation.h"
#ifdef GRASPKIT_HAVE_KDL
#include "kdl_ik.h"
#endif

namespace graspkit::cli {
namespace {

// Success means the pose within the paper's a3 = 0.001 mm and a4 = 0.1°, within the joint
// limits, checked by forward kinematics whatever the solver claims.
constexpr double kPositionTolerance_m = 1e-6;
constexpr double kOrientationTolerance_rad = DegToRad(0.1);

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Eigen::Isometry3d ParsePose(const std::string& text, bool degrees) {
  const std::vector<double> v = ParseNumbers(
      text, "--pose", 6, degrees ? "\"x y z roll pitch yaw\" (m, deg)" : "\"x y z roll pitch yaw\" (m, rad)");
  const double k = degrees ? kPi / 180.0 : 1.0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << v[0], v[1], v[2];
  X.linear() = RotationFromRpy(k * v[3], k * v[4], k * v[5]);
  return X;
}

struct Check {
  double position_m = 0.0;
  double orientation_rad = 0.0;
  bool ok = false;
};

// The independent check every solver's answer goes through.
Check Verify(const RobotModel& model, const Eigen::Isometry3d& X_BT, const JointVector& q) {
  Check c;
  if (!q.allFinite()) {
    c.position_m = c.orientation_rad = std::numeric_limits<double>::infinity();
    return c;
  }
  const Eigen::Isometry3d X = ForwardKinematics(model, q);
  c.position_m = (X.translation() - X_BT.translation()).norm();
  c.orientation_rad = RotationDistance(X.linear(), X_BT.linear());
  c.ok = c.position_m <= kPositionTolerance_m && c.orientation_rad <= kOrientationTolerance_rad &&
         model.WithinLimits(q, 1e-9);
  return c;
}

nlohmann::json ToJson(const JointVector& q) { return std::vector<double>(q.data(), q.data() + 6); }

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
  JointVector q_current = JointVector::Zero();
  if (!o.current.empty()) {
    const std::vector<double> v = ParseNumbers(o.current, "--current", 6, "\"q1 ... q6\" (rad)");
    q_current = Eigen::Map<const JointVector>(v.data());
    if (!model.WithinLimits(q_current)) {
      throw UsageError("--current joints lie outside the " + model.name() + " joint limits: \"" + o.current +
                       "\"");
    }
  }

  IkResult result;
  std::vector<JointVector> solutions;
  const auto t0 = Clock::now();
  if (o.solver == "analytic") {
    solutions = AnalyticIk(model, X_BT);
    const std::optional<JointVector> q = NearestAnalyticIk(model, X_BT, q_current);
    if (q) {
      result.status = IkStatus::kSuccess;
      result.q = *q;
    } else {
      result.status = IkStatus::kUnreachable;
      result.reason = "no closed-form branch reaches the pose within the joint limits";
    }
  } else if (o.solver == "ga-newton") {
    GaNewtonParams params;
    params.seed = o.seed;
    result = GaNewtonIk(model, X_BT, params);
  } else {
    result = NewtonIk(model, X_BT, q_current);
  }
  const double ms = MillisecondsSince(t0);
  const Check check = Verify(model, X_BT, result.q);
  const bool ok = result && check.ok;

  if (o.json) {
    const Eigen::Vector3d rpy = RpyFromRotation(X_BT.linear());
    nlohmann::json j = {{"robot", model.name()},
                        {"solver", o.solver},
                        {"pose",
                         {{"xyz_m", {X_BT.translation().x(), X_BT.translation().y(), X_BT.translation().z()}},
                          {"rpy_rad", {rpy.x(), rpy.y(), rpy.z()}}}},
                        {"success", ok},
                        {"status", ToString(result.status)},
                        {"reason", result.reason},
                        {"q_rad", ToJson(result.q)},
                        {"position_error_m", check.position_m},
                        {"orientation_error_deg", RadToDeg(check.orientation_rad)},
                        {"time_ms", ms}};
    if (o.solver == "analytic") {
      nlohmann::json all = nlohmann::json::array();
      for (const JointVector& q : solutions) all.push_back(ToJson(q));
      j["solutions_rad"] = all;
    } else {
      j["ga_generations"] = result.ga_generations;
      j["ga_evaluations"] = result.ga_evaluations;
      j["newton_iterations"] = result.newton_iterations;
      j["newton_rejected_steps"] = result.newton_rejected_steps;
      j["rounds"] = result.rounds;
    }
    PrintJson(j);
  } else {
    std::printf("robot %s, solver %s: %s\n", model.name().c_str(), o.solver.c_str(),
                ok ? "success" : "failed");
    const char* label = ok ? "q" : "best q";
    std::printf("%-6s (rad)", label);
    for (int i = 0; i < 6; ++i) std::printf(" %9.5f", result.q[i]);
    std::printf("\n%-6s (deg)", label);
    for (int i = 0; i < 6; ++i) std::printf(" %9.3f", RadToDeg(result.q[i]));
    std::printf("\nerror        position %.3g m, orientation %.3g deg\n", check.position_m,
                RadToDeg(check.orientation_rad));
    if (o.solver == "analytic") {
      std::printf("branches     %zu within the limits (the one nearest the current joints is shown)\n",
                  solutions.size());
    } else if (o.solver == "newton") {
      std::printf("iterations   %d Newton steps (%d more rejected)\n", result.newton_iterations,
                  result.newton_rejected_steps);
    } else {
      std::printf(
          "iterations   %d GA generations (%d fitness evaluations), %d Newton steps (%d more rejected), "
          "%d hand-over(s)\n",
          result.ga_generations, result.ga_evaluations, result.newton_iterations,
          result.newton_rejected_steps, result.rounds);
    }
    std::printf("time         %.3f ms\n", ms);
  }
  if (!ok) {
    throw std::runtime_error("no IK solution for --pose \"" + o.pose + "\": " +
                             (result.reason.empty() ? "the answer misses the 0.001 mm / 0.1 deg tolerance"
                                                    : result.reason));
  }
}

// ---------------------------------------------------------------------------------------------
// graspkit bench ik

const std::vector<std::string> kBenchSolvers = {"analytic", "ga-newton", "ga", "newton", "kdl-nr-jl",
                                                "kdl-nr-jl-restarts"};

struct BenchOptions {
  std::string robot = "ur5";
  int n = 1200;
  std::uint64_t seed = 1;
  std::vector<std::string> solvers;
  double kdl_budget_ms = 5.0;
  int max_rounds = GaNewtonParams{}.max_rounds;               // of ga-newton
  double tabu_radius_rad = GaNewtonParams{}.tabu_radius_rad;  // of ga-newton
  std::string plots;
  bool json = false;
  bool retime = true;
};

struct Trial {
  double ms = 0.0;
  Check check;
};

// What GA-Newton reports about one trial besides the joints.
struct GaNewtonStats {
  int rounds = 0;
  int ga_generations = 0;
  int ga_evaluations = 0;
  int newton_iterations = 0;
  int newton_rejected_steps = 0;
  bool success = false;
};

struct SolverRun {
  std::string name;
  std::vector<Trial> trials;
  int retimed = 0;                       // trials timed again after an involuntary context switch
  std::vector<GaNewtonStats> ga_newton;  // per trial, for ga-newton only
};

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

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * (v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

nlohmann::json Summary(const SolverRun& run) {
  std::vector<double> ms;
  double max_pos = 0.0, max_ori = 0.0;
  int ok = 0;
  for (const Trial& t : run.trials) {
    ms.push_back(t.ms);
    max_pos = std::max(max_pos, t.check.position_m);
    max_ori = std::max(max_ori, t.check.orientation_rad);
    ok += t.check.ok;
  }
  double mean = 0.0;
  for (const double m : ms) mean += m;
  mean /= ms.size();
  nlohmann::json j = {{"name", run.name},
                      {"success_rate", static_cast<double>(ok) / run.trials.size()},
                      {"failures", static_cast<int>(run.trials.size()) - ok},
                      {"mean_ms", mean},
                      {"median_ms", Percentile(ms, 0.5)},
                      {"p95_ms", Percentile(ms, 0.95)},
                      {"max_ms", *std::max_element(ms.begin(), ms.end())},
                      {"max_position_error_m", max_pos},
                      {"max_orientation_error_deg", RadToDeg(max_ori)},
                      {"retimed_trials", run.retimed}};
  if (!run.ga_newton.empty()) {
    // A first hand-over fails when its Newton phase does not converge: the GA restarts (or, at
    // max_rounds = 1, the solve fails).
    int first_failed = 0, max_rounds = 0;
    double rounds = 0, generations = 0, evaluations = 0, iterations = 0, rejected = 0;
    for (const GaNewtonStats& g : run.ga_newton) {
      first_failed += g.rounds > 1 || !g.success;
      max_rounds = std::max(max_rounds, g.rounds);
      rounds += g.rounds;
      generations += g.ga_generations;
      evaluations += g.ga_evaluations;
      iterations += g.newton_iterations;
      rejected += g.newton_rejected_steps;
    }
    const double n = static_cast<double>(run.ga_newton.size());
    j["first_handover_failures"] = first_failed;
    j["rounds_mean"] = rounds / n;
    j["rounds_max"] = max_rounds;
    j["ga_generations_per_round_mean"] = generations / rounds;
    j["ga_evaluations_per_round_mean"] = evaluations / rounds;
    j["newton_iterations_per_round_mean"] = iterations / rounds;
    j["newton_rejected_steps_per_round_mean"] = rejected / rounds;
  }
  return j;
}

// What the plots need from the GA runs.
struct PlotData {
  std::vector<std::vector<double>> ga_fitness;  // per trial, per generation (Fig 10)
  IkResult ga_newton_example;  // the first trial solved in one hand-over, else trial 0 (Fig 11)
  int example_trial = 0;
  const SolverRun* ga_newton = nullptr;         // Figs 12, 13
};

// The plot folder, created up front so that a bad --plots fails before the bench runs.
void CreatePlotFolder(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  GRASPKIT_CHECK_DATA(!ec && std::filesystem::is_directory(dir), "cannot create the plot folder ",
                      dir.string(), ec ? ": " + ec.message() : "");
}

// Draws Figs 10-13 with gnuplot in a scratch folder; on success moves the PNGs into `dir` and
// writes the .dat files and the script (plots.gp) there too, so that `cd DIR && gnuplot
// plots.gp` redraws them. On failure nothing in `dir` is touched. Returns the PNG paths.
std::vector<std::string> WritePlots(const std::filesystem::path& dir, const PlotData& d,
                                    const std::string& robot, int n) {
  GnuplotJob job;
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
      os << g << ' ' << (g < first.size() ? first[g] : first.back()) << ' ' << Percentile(at, 0.5) << '\n';
    }
    job.inputs.emplace_back("fig10_ga_fitness.dat", os.str());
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
    job.inputs.emplace_back("fig11_ga_newton_error.dat", os.str());
  }
  // Figs 12, 13: every GA–Newton trial.
  {
    std::ostringstream err, time;
    err << "# trial  position_error_mm  orientation_error_deg\n";
    time << "# trial  time_ms\n";
    for (std::size_t i = 0; i < d.ga_newton->trials.size(); ++i) {
      const Trial& t = d.ga_newton->trials[i];
      err << i + 1 << ' ' << t.check.position_m * 1e3 << ' ' << RadToDeg(t.check.orientation_rad) << '\n';
      time << i + 1 << ' ' << t.ms << '\n';
    }
    job.inputs.emplace_back("fig12_errors.dat", err.str());
    job.inputs.emplace_back("fig13_time.dat", time.str());
  }
  const double mean_ms = Summary(*d.ga_newton)["mean_ms"].get<double>();
  std::ostringstream gp;
  gp << "# gnuplot script written by `graspkit bench ik --plots` (" << robot << ", " << n << " poses)\n"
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
  job.script = gp.str();
  std::vector<std::string> files;
  for (const char* f :
       {"fig10_ga_fitness.png", "fig11_ga_newton_error.png", "fig12_errors.png", "fig13_time.png"}) {
    job.outputs.emplace_back(f, dir / f);
    files.push_back((dir / f).string());
  }
  RunGnuplot(job);
  for (const auto& [name, contents] : job.inputs) WriteTextFileAtomic(dir / name, contents);
  WriteTextFileAtomic(dir / "plots.gp", job.script);
  return files;
}

void RunBenchIk(const BenchOptions& o) {
  const RobotModel model = RobotModel::FromName(o.robot);
  std::vector<std::string> names = o.solvers.empty() ? kBenchSolvers : o.solvers;
#ifndef GRASPKIT_HAVE_KDL
  const auto needs_kdl = [](const std::string& s) { return s.rfind("kdl", 0) == 0; };
  for (const std::string& s : o.solvers) {
    if (needs_kdl(s)) throw UsageError("solver " + s + " needs KDL, which this build lacks");
  }
  names.erase(std::remove_if(names.begin(), names.end(), needs_kdl), names.end());
#endif
  const bool plots = !o.plots.empty();
  if (plots && (std::find(names.begin(), names.end(), "ga") == names.end() ||
                std::find(names.begin(), names.end(), "ga-newton") == names.end())) {
    throw UsageError("--plots needs the ga and ga-newton solvers");
  }
  if (plots) CreatePlotFolder(o.plots);

  // The same poses for every solver: FK of uniform random joints within the limits.
  std::mt19937_64 rng(o.seed);
  std::vector<Eigen::Isometry3d> poses(o.n);
  for (auto& X : poses) X = ForwardKinematics(model, RandomJoints(model, rng));

  GaWorkspace workspace;
  PlotData plot;
  plot.ga_fitness.resize(o.n);
#ifdef GRASPKIT_HAVE_KDL
  bench::KdlIk kdl(model);
#endif
  std::vector<SolverRun> runs;
  std::vector<GaNewtonStats> ga_newton_stats;
  for (const std::string& name : names) {
    std::function<JointVector(int, const Eigen::Isometry3d&)> solve;
    if (name == "analytic") {
      solve = [&](int, const Eigen::Isometry3d& X) {
        return NearestAnalyticIk(model, X, JointVector::Zero()).value_or(JointVector::Constant(NAN));
      };
    } else if (name == "ga-newton") {
      ga_newton_stats.assign(o.n, GaNewtonStats{});
      solve = [&](int i, const Eigen::Isometry3d& X) {
        GaNewtonParams params;
        params.seed = TrialSeed(o.seed, i);
        params.max_rounds = o.max_rounds;
        params.tabu_radius_rad = o.tabu_radius_rad;
        IkResult r = GaNewtonIk(model, X, params, &workspace);
        GaNewtonStats& stats = ga_newton_stats[i];
        stats.rounds = r.rounds;
        stats.ga_generations = r.ga_generations;
        stats.ga_evaluations = r.ga_evaluations;
        stats.newton_iterations = r.newton_iterations;
        stats.newton_rejected_steps = r.newton_rejected_steps;
        stats.success = static_cast<bool>(r);
        if (plots && (i == 0 || (plot.ga_newton_example.rounds != 1 && r.rounds == 1))) {
          plot.example_trial = i;
          plot.ga_newton_example = r;
        }
        return r.q;
      };
    } else if (name == "ga") {
      solve = [&](int i, const Eigen::Isometry3d& X) {
        GaOnlyParams params;
        params.seed = TrialSeed(o.seed, i);
        IkResult r = GaIk(model, X, params, &workspace);
        if (plots) plot.ga_fitness[i] = std::move(r.fitness_per_generation);
        return r.q;
      };
    } else if (name == "newton") {
      solve = [&](int, const Eigen::Isometry3d& X) { return NewtonIk(model, X, JointVector::Zero()).q; };
#ifdef GRASPKIT_HAVE_KDL
    } else if (name == "kdl-nr-jl") {
      solve = [&](int, const Eigen::Isometry3d& X) {
        JointVector q;
        kdl.Solve(X, JointVector::Zero(), &q);
        return q;
      };
    } else if (name == "kdl-nr-jl-restarts") {
      // From the zero seed, then from random seeds within the limits until the pose is reached
      // or the time budget is spent (TRAC-IK's "KDL-RR" baseline). The seeds depend on the trial
      // only, so a solve timed again repeats the same attempts.
      solve = [&](int i, const Eigen::Isometry3d& X) {
        std::mt19937_64 restart_rng(TrialSeed(o.seed ^ 0x5deece66dULL, i));
        const auto t0 = Clock::now();
        JointVector q;
        JointVector seed = JointVector::Zero();
        while (true) {
          if (kdl.Solve(X, seed, &q) && Verify(model, X, q).ok) break;
          if (MillisecondsSince(t0) >= o.kdl_budget_ms) break;
          seed = RandomJoints(model, restart_rng);
        }
        return q;
      };
#endif
    } else {
      throw UsageError("unknown solver \"" + name + "\" for bench ik");
    }
    SolverRun run{name, {}, 0, {}};
    run.trials.reserve(o.n);
    solve(0, poses[0]);  // untimed warm-up: caches, lazy binding
    for (int i = 0; i < o.n; ++i) {
      Trial t;
      JointVector q;
      // A solve during which the scheduler gave the core to another process (a 4 ms tick on
      // this shared machine) is timed again, at most kMaxRetimes times; every solver is
      // deterministic given its trial, so the answer is the same (kdl-nr-jl-restarts may fit
      // more attempts into its budget undisturbed).
      for (int attempt = 0;; ++attempt) {
        const long switches = o.retime ? InvoluntaryContextSwitches() : 0;
        const auto t0 = Clock::now();
        q = solve(i, poses[i]);
        t.ms = MillisecondsSince(t0);
        if (!o.retime || InvoluntaryContextSwitches() == switches || attempt == kMaxRetimes) break;
        ++run.retimed;
      }
      t.check = Verify(model, poses[i], q);
      run.trials.push_back(t);
    }
    if (name == "ga-newton") run.ga_newton = ga_newton_stats;
    runs.push_back(std::move(run));
  }

  std::vector<std::string> plot_files;
  if (plots) {
    for (const SolverRun& run : runs) {
      if (run.name == "ga-newton") plot.ga_newton = &run;
    }
    plot_files = WritePlots(o.plots, plot, model.name(), o.n);
  }

  nlohmann::json solvers = nlohmann::json::array();
  for (const SolverRun& run : runs) solvers.push_back(Summary(run));
  if (o.json) {
    nlohmann::json j = {
        {"n", o.n},
        {"seed", o.seed},
        {"robot", model.name()},
        {"tolerance",
         {{"position_m", kPositionTolerance_m}, {"orientation_deg", RadToDeg(kOrientationTolerance_rad)}}},
        {"kdl_budget_ms", o.kdl_budget_ms},
        {"ga_newton", {{"max_rounds", o.max_rounds}, {"tabu_radius_rad", o.tabu_radius_rad}}},
        {"solvers", solvers}};
    if (plots) j["plots"] = plot_files;
    PrintJson(j);
    return;
  }
  std::printf(
      "%d random reachable %s poses (seed %llu), success = within %.3g mm / %.3g deg and the limits\n", o.n,
      model.name().c_str(), static_cast<unsigned long long>(o.seed), kPositionTolerance_m * 1e3,
      RadToDeg(kOrientationTolerance_rad));
  std::printf("%-20s %8s %10s %10s %10s %10s %12s %12s %8s\n", "solver", "success", "mean ms", "median ms",
              "p95 ms", "max ms", "max pos m", "max ori deg", "retimed");
  for (const nlohmann::json& s : solvers) {
    std::printf("%-20s %8.4f %10.4f %10.4f %10.4f %10.4f %12.3g %12.3g %8d\n",
                s["name"].get<std::string>().c_str(), s["success_rate"].get<double>(),
                s["mean_ms"].get<double>(), s["median_ms"].get<double>(), s["p95_ms"].get<double>(),
                s["max_ms"].get<double>(), s["max_position_error_m"].get<double>(),
                s["max_orientation_error_deg"].get<double>(), s["retimed_trials"].get<int>());
  }
  for (const nlohmann::json& s : solvers) {
    if (!s.contains("first_handover_failures")) continue;
    std::printf(
        "ga-newton: %d of %d first hand-overs failed (max_rounds %d, tabu %.3g rad); rounds mean %.3f, "
        "max %d; per round %.2f GA generations, %.2f Newton steps, %.2f rejected\n",
        s["first_handover_failures"].get<int>(), o.n, o.max_rounds, o.tabu_radius_rad,
        s["rounds_mean"].get<double>(), s["rounds_max"].get<int>(),
        s["ga_generations_per_round_mean"].get<double>(), s["newton_iterations_per_round_mean"].get<double>(),
        s["newton_rejected_steps_per_round_mean"].get<double>());
  }
  std::printf("(wall-clock time per solve on one thread; %s compare solvers within one run)\n",
              o.retime ? "solves interrupted by the scheduler were timed again;" : "");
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
  cmd->add_option("--seed", o->seed, "Random seed of the GA")->capture_default_str();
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
  cmd->add_option("--n", o->n, "Number of poses")->check(CLI::Range(1, 1000000))->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the poses and of the solvers")->capture_default_str();
  cmd->add_option("--robot", o->robot, "Arm: ur5 or ur5e")->capture_default_str();
  cmd->add_option("--solvers", o->solvers, "Only these solvers (default all)")
      ->delimiter(',')
      ->check(CLI::IsMember(kBenchSolvers));
  cmd->add_option("--kdl-budget-ms", o->kdl_budget_ms, "Time budget per pose of kdl-nr-jl-restarts")
      ->check(Positive())
      ->capture_default_str();
  cmd->add_option("--max-rounds", o->max_rounds, "GA-Newton: at most this many GA hand-overs per pose")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--tabu-radius", o->tabu_radius_rad,
                  "GA-Newton: tabu radius (rad, per joint) round a failed hand-over's end point; 0 = off")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--plots", o->plots, "Write the paper's Figs 10-13 as PNG (gnuplot) into this folder");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("--no-retime", [o](std::int64_t) { o->retime = false; },
                "Keep the times of solves interrupted by the scheduler (by default they are timed again)");
  cmd->callback([o] { RunBenchIk(*o); });
}

}  // namespace graspkit::cli
