#pragma once
/// @file
/// The IK bench harness behind `graspkit bench ik` (issue 3): the solvers on the same random
/// reachable poses, each answer checked by forward kinematics (CheckIkSolution), with per-solver
/// summaries and the GA convergence data of the paper's Figs 10-13. Part of graspkit_bench, a
/// static library of this tree that is neither installed nor exported; it is the only user of the
/// KDL baseline (kdl_ik.h), when orocos_kdl was found.

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "graspkit/core/kinematics/ga_newton_ik.h"
#include "graspkit/core/kinematics/ik_solve.h"
#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit::bench {

/// The solvers the bench compares.
enum class IkBenchSolver {
  kAnalytic,         ///< "analytic": closed form, the branch nearest q = 0.
  kGaNewton,         ///< "ga-newton": the paper's GA–Newton (Fig 9).
  kGa,               ///< "ga": the GA alone (Fig 10).
  kNewton,           ///< "newton": damped Newton from q = 0.
  kKdlNrJl,          ///< "kdl-nr-jl": KDL's NR_JL from q = 0 (needs KDL).
  kKdlNrJlRestarts,  ///< "kdl-nr-jl-restarts": NR_JL from q = 0, then from random seeds until the
                     ///< pose is reached or the time budget is spent (TRAC-IK's "KDL-RR"; needs KDL).
};

/// Every bench solver, in the order above (the default run order).
const std::vector<IkBenchSolver>& AllIkBenchSolvers();
/// The names of AllIkBenchSolvers(), in the same order.
std::vector<std::string> IkBenchSolverNames();

/// "analytic", "ga-newton", "ga", "newton", "kdl-nr-jl" or "kdl-nr-jl-restarts".
const char* ToString(IkBenchSolver solver);
/// @throws std::invalid_argument naming `name` and the allowed names.
IkBenchSolver ParseIkBenchSolver(const std::string& name);

/// True for the KDL solvers.
bool NeedsKdl(IkBenchSolver solver);
/// Whether this build has the KDL baseline (orocos_kdl was found).
bool HasKdl();

/// What RunIkBench runs.
struct IkBenchParams {
  RobotModel model = RobotModel::Ur5();
  int n = 1200;            ///< Number of poses. @pre ≥ 1.
  std::uint64_t seed = 1;  ///< Seed of the poses and of every solver's trials.
  /// The solvers, run in this order; empty: all of AllIkBenchSolvers() this build has.
  /// @pre no KDL solver unless HasKdl().
  std::vector<IkBenchSolver> solvers;
  double kdl_budget_ms = 5.0;  ///< Time budget per pose of kdl-nr-jl-restarts, ms. @pre > 0.
  int max_rounds = GaNewtonParams{}.max_rounds;               ///< ga-newton's. @pre ≥ 1.
  double tabu_radius_rad = GaNewtonParams{}.tabu_radius_rad;  ///< ga-newton's, rad. @pre ≥ 0.
  /// Keep the GA convergence data of Figs 10 and 11 (IkBenchResult::convergence).
  /// @pre the solvers include ga and ga-newton.
  bool record_convergence = false;
  /// Time again (at most 5 times) a solve during which the scheduler took the CPU from this
  /// process; every solver is deterministic given its trial, so the answer does not change.
  bool retime = true;

  /// @throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

/// One solve of one pose.
struct IkTrial {
  double ms = 0.0;  ///< Wall-clock time of the solve, milliseconds.
  IkCheck check;    ///< Of the answer, with the default IkTolerances (a3, a4, the limits).
};

/// What GA–Newton reports about one trial besides the joints.
struct GaNewtonTrialStats {
  int rounds = 0;
  int ga_generations = 0;
  int ga_evaluations = 0;
  int newton_iterations = 0;
  int newton_rejected_steps = 0;
  bool success = false;
};

/// One solver on every pose.
struct IkSolverRun {
  IkBenchSolver solver = IkBenchSolver::kAnalytic;
  std::vector<IkTrial> trials;                ///< One per pose, in pose order.
  int retimed = 0;                            ///< Trials timed again (IkBenchParams::retime).
  std::vector<GaNewtonTrialStats> ga_newton;  ///< Per trial, for ga-newton only.
};

/// The figures of one run that `bench ik` reports.
struct IkSolverSummary {
  std::string name;
  double success_rate = 0.0;  ///< Trials whose answer passed the check, fraction.
  int failures = 0;
  double mean_ms = 0.0, median_ms = 0.0, p95_ms = 0.0, max_ms = 0.0;
  double max_position_error_m = 0.0;
  double max_orientation_error_rad = 0.0;
  int retimed_trials = 0;
  /// ga-newton only (has_ga_newton): a first hand-over fails when its Newton phase does not
  /// converge, so the GA restarts (or, at max_rounds = 1, the solve fails).
  bool has_ga_newton = false;
  int first_handover_failures = 0;
  double rounds_mean = 0.0;
  int rounds_max = 0;
  double ga_generations_per_round_mean = 0.0;
  double ga_evaluations_per_round_mean = 0.0;
  double newton_iterations_per_round_mean = 0.0;
  double newton_rejected_steps_per_round_mean = 0.0;
};

/// @pre run.trials not empty.
IkSolverSummary Summarize(const IkSolverRun& run);

/// The GA convergence data (IkBenchParams::record_convergence).
struct IkConvergence {
  /// The GA alone: per trial, its best fitness per generation (eq 14, mm² + deg²) (Fig 10).
  std::vector<std::vector<double>> ga_fitness;
  /// GA–Newton on the first trial solved in one hand-over, else on trial 0 (Fig 11).
  IkResult ga_newton_example;
  int example_trial = 0;  ///< Its index, from 0.
};

/// The outcome of RunIkBench.
struct IkBenchResult {
  IkBenchParams params;           ///< As run, `solvers` filled in.
  std::vector<IkSolverRun> runs;  ///< One per solver, in params.solvers order.
  IkConvergence convergence;      ///< Filled when params.record_convergence.
  IkTolerances tolerances;        ///< What a trial's check accepted.

  /// The run of `solver`; nullptr when it did not run.
  const IkSolverRun* Find(IkBenchSolver solver) const;
};

/// Runs every solver of `params` on the same n poses: FK of uniform random joints within the
/// limits, from std::mt19937_64(params.seed). Trial i of a seeded solver uses a seed derived
/// from (params.seed, i), so a run is repeatable apart from its times. Each solver gets one
/// untimed warm-up solve first.
/// @throws std::invalid_argument when params are invalid (IkBenchParams::Validate).
IkBenchResult RunIkBench(IkBenchParams params);

/// The plain-text report of `graspkit bench ik`: a line naming the poses and the tolerances, a
/// table with one row per solver (Summarize), ga-newton's hand-over figures and a note on the
/// times; every line ends in '\n'.
std::string FormatIkBenchReport(const IkBenchResult& result);

/// The gnuplot files of Figs 10-13 for a result with convergence data: the data files, the
/// script (run in the folder that holds them, it writes the PNGs there) and the PNG names.
struct IkBenchPlots {
  std::vector<std::pair<std::string, std::string>> data;  ///< File name → contents.
  std::string script;                                     ///< plots.gp.
  std::vector<std::string> images;                        ///< The PNGs the script writes.
};
/// @throws std::invalid_argument when the result has no convergence data or no ga-newton run.
IkBenchPlots MakeIkBenchPlots(const IkBenchResult& result);

/// Draws MakeIkBenchPlots' figures with gnuplot in a scratch folder; on success moves the PNGs
/// into `dir` and writes the data files and the script (plots.gp) there too, so that
/// `cd DIR && gnuplot plots.gp` redraws them. On failure nothing in `dir` is touched.
/// @returns the PNGs' paths. @throws as MakeIkBenchPlots; DataError as RunGnuplot.
std::vector<std::string> WriteIkBenchPlots(const IkBenchResult& result, const std::filesystem::path& dir);

/// The JSON report of `graspkit bench ik --json`: n, seed, robot, tolerance (position_m,
/// orientation_deg), kdl_budget_ms, ga_newton (max_rounds, tabu_radius_rad) and solvers, one
/// object a run (IkSolverSummaryJson). The caller adds "plots".
nlohmann::json IkBenchJson(const IkBenchResult& result);

/// One run's row of IkBenchJson: the fields of IkSolverSummary, the orientation error in degrees
/// (max_orientation_error_deg), and the ga-newton figures only when has_ga_newton.
nlohmann::json IkSolverSummaryJson(const IkSolverSummary& summary);

/// The JSON report of `graspkit ik --json` for one solve of `X_BT` (tool T in base B) on the arm
/// `robot`: robot, solver, pose (xyz_m, rpy_rad: RpyFromRotation), success, status, reason,
/// q_rad, position_error_m, orientation_error_deg, time_ms; then solutions_rad (every branch)
/// for the analytic solver, else the GA and Newton counters and the rounds.
nlohmann::json IkSolveJson(const std::string& robot, const Eigen::Isometry3d& X_BT,
                           const IkSolveResult& solve);

/// The text report of `graspkit ik` for one solve: success, q in rad and deg ("best q" on a
/// failure), the residual, the branch or iteration counts of the solver, the time.
std::string FormatIkSolveReport(const std::string& robot, const IkSolveResult& solve);

}  // namespace graspkit::bench
