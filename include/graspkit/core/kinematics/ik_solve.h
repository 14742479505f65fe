#pragma once
/// @file
/// Inverse kinematics by solver name, and the independent check every answer goes through
/// (SPEC §6, paper §3.3): what `graspkit ik` does, as a library call.
///
/// Three solvers reach the same target X_BT (tool T in base B):
/// - `kAnalytic`: the closed form (analytic_ik.h), the branch nearest the current joints;
/// - `kGaNewton`: the paper's GA–Newton (ga_newton_ik.h, Fig 9);
/// - `kNewton`: plain damped Newton seeded at the current joints.
///
/// Whatever a solver claims, success means CheckIkSolution passes: forward kinematics of the
/// answer within the paper's a3 = 0.001 mm and a4 = 0.1° of the target, inside the joint limits.

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "graspkit/core/angles.h"
#include "graspkit/core/kinematics/ga_newton_ik.h"
#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit {

/// The inverse kinematics solvers SolveIk can run.
enum class IkSolver {
  kAnalytic,  ///< "analytic": closed form, the branch nearest IkRequest::q_current.
  kGaNewton,  ///< "ga-newton": the paper's GA–Newton (§3.3, Fig 9).
  kNewton,    ///< "newton": damped Newton from IkRequest::q_current.
};

/// Every IkSolver, in the order above.
inline constexpr std::array<IkSolver, 3> kIkSolvers = {IkSolver::kAnalytic, IkSolver::kGaNewton,
                                                       IkSolver::kNewton};

/// "analytic", "ga-newton" or "newton".
const char* ToString(IkSolver solver);

/// The solver named `name` (as ToString writes it; case-sensitive).
/// @throws std::invalid_argument naming `name` and the allowed names.
IkSolver ParseIkSolver(const std::string& name);

/// `text` "x y z roll pitch yaw" → X_BT: the tool position in the base frame (m) and fixed-axis
/// X-Y-Z angles, R = Rz(yaw) Ry(pitch) Rx(roll), in radians (degrees with `degrees`).
/// @throws std::invalid_argument as ParseNumbers (core/text.h), naming `what`.
Eigen::Isometry3d ParseToolPose(const std::string& text, const std::string& what, bool degrees);

/// What counts as a solution: the paper's Newton tolerances (§3.3) and the joint limits.
struct IkTolerances {
  double position_m = 1e-6;                ///< paper a3 = 0.001 mm, Euclidean, metres. @pre ≥ 0.
  double orientation_rad = DegToRad(0.1);  ///< paper a4 = 0.1°, geodesic angle, radians. @pre ≥ 0.
  double joint_limit_rad = 1e-9;           ///< How far past a joint limit q may lie, radians. @pre ≥ 0.

  /// @throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

/// The outcome of CheckIkSolution.
struct IkCheck {
  double position_m = 0.0;       ///< |p(FK(q)) − p(X_BT)|, metres; +∞ when q is not finite.
  double orientation_rad = 0.0;  ///< Geodesic angle between the rotations, radians, in [0, π];
                                 ///< +∞ when q is not finite.
  bool within_limits = false;    ///< q inside the joint limits (± IkTolerances::joint_limit_rad).
  bool ok = false;               ///< All of: q finite, both errors within tolerance, within_limits.

  explicit operator bool() const { return ok; }
};

/// Checks `q` against the target by forward kinematics, independently of the solver that
/// produced it. A non-finite q (a solver's "no answer") is not an error: it fails the check with
/// infinite errors.
/// @param X_BT the target, tool T in base B.
/// @throws std::invalid_argument when the tolerances are invalid.
IkCheck CheckIkSolution(const RobotModel& model, const Eigen::Isometry3d& X_BT, const JointVector& q,
                        const IkTolerances& tolerances = {});

/// What SolveIk is asked to do.
struct IkRequest {
  IkSolver solver = IkSolver::kGaNewton;
  /// The arm's current joints, radians: the analytic solver returns the branch nearest them
  /// (and keeps q6 at a wrist singularity); Newton starts from them; GA–Newton ignores them.
  /// @pre finite and within the model's joint limits.
  JointVector q_current = JointVector::Zero();
  /// GA–Newton's settings, its random seed (`ga_newton.seed`) included.
  GaNewtonParams ga_newton;
  /// Newton's settings for `kNewton` (GA–Newton uses ga_newton.newton).
  NewtonParams newton;
  /// What CheckIkSolution accepts.
  IkTolerances tolerances;
};

/// The outcome of SolveIk.
struct IkSolveResult {
  IkSolver solver = IkSolver::kGaNewton;
  /// The solver's own report: status, reason, the joints (on failure the best found, zeros when
  /// nothing was found) and, for the iterative solvers, the GA and Newton counters.
  IkResult ik;
  /// kAnalytic only: every closed-form solution within the joint limits (AnalyticIk), up to 8;
  /// `ik.q` is the one nearest the current joints. Empty for the other solvers.
  std::vector<JointVector> branches;
  /// CheckIkSolution of `ik.q` with the request's tolerances.
  IkCheck check;
  /// Wall-clock time of the solve (not of the check), milliseconds.
  double time_ms = 0.0;

  /// The solver reports success and its answer passes the check.
  bool success() const { return static_cast<bool>(ik) && check.ok; }
  explicit operator bool() const { return success(); }
};

/// Solves FK(q) = X_BT with `request.solver`, then checks the answer (CheckIkSolution). An
/// unreachable pose or a run that does not converge is a result that converts to false and says
/// why in `ik.reason` (empty when the solver succeeded but the check failed).
/// @param X_BT the target, tool T in base B; a finite rigid transform.
/// @throws std::invalid_argument when X_BT is not a finite rigid transform, q_current is not
///   finite or lies outside the joint limits, the parameters of the chosen solver or the
///   tolerances are invalid, or (kAnalytic) the model lacks the UR geometry.
IkSolveResult SolveIk(const RobotModel& model, const Eigen::Isometry3d& X_BT, const IkRequest& request);

}  // namespace graspkit
