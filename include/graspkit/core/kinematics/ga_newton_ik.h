#pragma once
/// @file
/// The paper's inverse kinematics (SPEC §6, §3.3, Fig 9): a genetic algorithm finds joint angles
/// near the target, and its best individual seeds Newton iteration, which polishes it to
/// 0.001 mm / 0.1°. Also the two halves alone: `GaIk` (the paper's Fig 10 baseline) and
/// `NewtonIk` (plain damped Newton from a given seed).
///
/// Outcomes are values (ruckig/OMPL habit): an unreachable pose or a run that does not converge
/// is an `IkResult` that converts to false and says why; exceptions are kept for contract
/// violations (bad parameters, a non-finite target, a seed outside the limits).
///
/// Units of the GA fitness (eqs 14-16): the paper does not state them; its threshold
/// a1 = 1200 fits millimetres and degrees, so δ1 is in mm² and δ2 in deg² here.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "graspkit/core/angles.h"
#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit {

/// How far an achieved tool pose X is from the target, in the paper's measures.
struct PoseError {
  double position_m = 0.0;       ///< Euclidean |p_target − p|, metres.
  double position_l1_m = 0.0;    ///< error2, eq 17: |Δx| + |Δy| + |Δz|, metres.
  double orientation_rad = 0.0;  ///< Geodesic angle of R_target⁻¹·R, radians, in [0, π].
  double rpy_l1_rad = 0.0;       ///< error3, eq 18: |Δα| + |Δβ| + |Δγ| (RPY, each wrapped), radians.
  double fitness = 0.0;          ///< error1, eq 14: δ1 [mm²] + δ2 [deg²] (eqs 15, 16).
};

/// All the measures of PoseError between X_target and X (both tool in base).
PoseError ComputePoseError(const Eigen::Isometry3d& X_target, const Eigen::Isometry3d& X);

/// The genetic algorithm of §3.3. Fields marked "paper" carry the paper's values; the paper
/// gives no numbers for the others ("ours").
struct GaParams {
  int population_size = 50;            ///< paper. @pre ≥ 4.
  double crossover_probability = 0.8;  ///< paper: chance that a member of population 1 joins the
                                       ///< crossover population 2. @pre in [0, 1].
  double mutation_probability = 0.2;   ///< paper: chance that a member is mutated. @pre in [0, 1].
  int greedy_candidates = 4;           ///< ours: greedy initialisation keeps the best of this many
                                       ///< uniform draws per individual. @pre ≥ 1.
  double local_search_pull_probability = 0.5;  ///< paper, eq 13: "rand < 0.5". @pre in [0, 1].
  double local_search_step = 0.01;     ///< paper, eq 13: rand2 ∈ [−step, step], genes. @pre ≥ 0.
  int annealing_steps = 10;            ///< ours: simulated-annealing moves around each
                                       ///< generation's best. @pre ≥ 0.
  double annealing_step = 0.02;        ///< ours: largest gene change of a move at generation 0.
                                       ///< @pre > 0.
  double annealing_temperature = 0.1;  ///< ours: start temperature, as a fraction of the best
                                       ///< fitness. @pre > 0.
  double annealing_cooling = 0.9;      ///< ours: temperature and step factor per generation and
                                       ///< per move. @pre in (0, 1].
  double handover_fitness = 1200.0;    ///< paper a1: hand over to Newton below this fitness
                                       ///< (mm² + deg²). @pre ≥ 0.
  int max_generations = 16;            ///< paper a2: hand over after this many generations. @pre ≥ 0.
  /// ours: test the a1 threshold after every evaluation batch (the initial population, each
  /// generation's offspring, each annealing move) and hand over at once, rather than once per
  /// generation as the paper's flow chart does. The same criterion, met sooner.
  bool early_handover = true;

  /// @throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

/// Damped Newton (Levenberg-Marquardt style least squares) on the 6-D pose error.
struct NewtonParams {
  double position_tolerance_m = 1e-6;                ///< paper a3 = 0.001 mm on eq 17. @pre > 0.
  double orientation_tolerance_rad = DegToRad(0.1);  ///< paper a4 = 0.1°, on the geodesic angle
                                                     ///< (see docs/kinematics.md). @pre > 0.
  /// Accepted steps (iterations) per hand-over; the paper converges within 25 (Fig 11). @pre ≥ 1.
  int max_iterations = 25;
  /// ours: the Newton phase of a hand-over gives up at its max_rejected_steps-th rejected step
  /// (one that does not reduce |e|: q stays, the damping grows ×10). A rejected step costs a
  /// forward kinematics and Jacobian but is no iteration. @pre ≥ 1.
  int max_rejected_steps = 10;
  double damping = 1e-4;     ///< ours: λ of Δq = Jᵀ(J·Jᵀ + λ²I)⁻¹e. @pre ≥ 0.
  double max_step_rad = 0.5; ///< ours: a step is scaled down so no joint moves more. @pre > 0.

  /// @throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

/// GA–Newton (Fig 9).
struct GaNewtonParams {
  GaParams ga;
  NewtonParams newton;
  /// ours: when Newton does not converge, the GA starts again from a fresh greedy population,
  /// at most this many hand-overs in all. @pre ≥ 1.
  int max_rounds = 30;
  /// ours: after a failed hand-over the GA penalises individuals whose joints all lie within
  /// this distance (each joint, modulo 2π) of where Newton got stuck, so that the next round
  /// seeds Newton in another basin. 0 turns it off. @pre ≥ 0.
  double tabu_radius_rad = 1.5;
  std::uint64_t seed = 1;  ///< Random generator seed; the same seed gives the same result.

  /// @throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

/// The GA alone (the paper's Fig 10 baseline): it stops when the best individual is within the
/// tolerances (the paper's 0.01 mm / 0.1° for Fig 10) or after ga.max_generations.
struct GaOnlyParams {
  GaParams ga = [] {
    GaParams p;
    p.max_generations = 100;
    return p;
  }();
  double position_tolerance_m = 1e-5;                ///< paper (Fig 10): 0.01 mm. @pre > 0.
  double orientation_tolerance_rad = DegToRad(0.1);  ///< paper (Fig 10): 0.1°. @pre > 0.
  std::uint64_t seed = 1;

  /// @throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

/// Why an inverse kinematics run ended.
enum class IkStatus {
  kSuccess,       ///< Within the tolerances and the joint limits.
  kUnreachable,   ///< The target is provably out of reach (farther than the arm's reach bound).
  kNotConverged,  ///< No run met the tolerances (the pose may be unreachable within the limits).
};

/// "success", "unreachable" or "not converged".
const char* ToString(IkStatus status);

/// The outcome of an inverse kinematics run.
struct IkResult {
  IkStatus status = IkStatus::kNotConverged;
  std::string reason;                 ///< Empty on success; one line otherwise.
  JointVector q = JointVector::Zero();  ///< The solution; on failure the best joints found (zeros
                                        ///< when the target was rejected as unreachable).
  PoseError error;                    ///< Of FK(q) against the target.
  int ga_generations = 0;             ///< GA generations, all rounds.
  int ga_evaluations = 0;             ///< Fitness evaluations, all rounds.
  int newton_iterations = 0;          ///< Accepted Newton steps (iterations), all rounds.
  int newton_rejected_steps = 0;      ///< Newton steps rejected by the damping rule, all rounds.
  int rounds = 0;                     ///< Hand-overs from the GA to Newton.
  /// Best fitness (eq 14) of the population after initialisation and after each generation, all
  /// rounds in order (Figs 10, 11).
  std::vector<double> fitness_per_generation;
  /// The error of each Newton iterate, all rounds in order (Fig 11): per round the seed, then
  /// one entry per accepted step (rejected steps leave the iterate unchanged and add none), so
  /// newton_errors.size() == rounds + newton_iterations.
  std::vector<PoseError> newton_errors;

  explicit operator bool() const { return status == IkStatus::kSuccess; }
};

/// Buffers the GA reuses between runs, so that repeated solves do not allocate. Not shared
/// between threads.
class GaWorkspace {
 public:
  GaWorkspace() = default;

 private:
  friend class GaEngine;
  std::vector<JointVector> genes_, sorted_genes_, joints_, tabu_;
  std::vector<double> fitness_, sorted_fitness_;
  std::vector<Eigen::Isometry3d> poses_;
  std::vector<std::pair<double, int>> order_;
  std::vector<int> mating_;
};

/// GA–Newton inverse kinematics (Fig 9): the GA (eqs 13-16) runs until its best fitness is below
/// a1 or for a2 generations, then Newton iterates from the best individual until eq 17 < a3 and
/// the orientation error < a4. Beyond the paper, a hand-over whose Newton phase does not converge
/// makes its end point tabu and restarts the GA, up to params.max_rounds hand-overs. A target
/// beyond RobotModel::reach_bound_m() returns kUnreachable at once. Deterministic for a given
/// params.seed; `workspace` (optional) saves the allocations of repeated solves.
/// @pre X_BT a finite rigid transform; params valid.
/// @throws std::invalid_argument when a precondition fails (never for an unreachable pose).
IkResult GaNewtonIk(const RobotModel& model, const Eigen::Isometry3d& X_BT, const GaNewtonParams& params = {},
                    GaWorkspace* workspace = nullptr);

/// The GA alone (Fig 10); `newton_errors` stays empty.
/// @throws std::invalid_argument as GaNewtonIk.
IkResult GaIk(const RobotModel& model, const Eigen::Isometry3d& X_BT, const GaOnlyParams& params = {},
              GaWorkspace* workspace = nullptr);

/// Plain damped Newton from `q_seed` (the classic solver whose dependence on the seed the paper
/// sets out to fix).
/// @throws std::invalid_argument when X_BT is not a finite rigid transform, the parameters are
///   invalid, or q_seed is not finite or lies outside the joint limits.
IkResult NewtonIk(const RobotModel& model, const Eigen::Isometry3d& X_BT, const JointVector& q_seed,
                  const NewtonParams& params = {});

}  // namespace graspkit
