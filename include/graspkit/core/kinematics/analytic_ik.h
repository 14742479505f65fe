#pragma once
/// @file
/// Closed-form inverse kinematics of the UR arms (SPEC §6 "beyond the paper": the reference and
/// cross-check for the paper's GA–Newton solver).
///
/// The standard decomposition for the UR geometry (joints 2-4 parallel, wrist centre at frame
/// 5): q1 from the wrist centre (2 branches, "shoulder left/right"), q5 from the tool position
/// along joint 2's axis (2 branches, "wrist up/down"), q6 from the base z axis seen in the tool,
/// q3 by the law of cosines in the arm plane (2 branches, "elbow up/down"), then q2 and q4.
/// Up to 8 solutions.
///
/// Singularities are handled without NaN: at the wrist singularity (sin q5 = 0, joints 4 and 6
/// aligned) q6 is free and takes the reference value (0, or the current q6 for
/// NearestAnalyticIk) with q4 absorbing the rest; at the shoulder singularity (wrist centre at
/// distance d4 from the base z axis) and at full elbow stretch the cosines are clamped, so the
/// branches merge. Every candidate is checked by forward kinematics before it is returned.

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit {

/// Largest position and orientation residual |FK(q) − X| an analytic solution may have.
inline constexpr double kAnalyticIkPositionTolerance_m = 1e-8;
inline constexpr double kAnalyticIkOrientationTolerance_rad = 1e-8;

/// All closed-form solutions of FK(q) = X_BT: verified by forward kinematics, each joint
/// wrapped by a multiple of 2π into the model's limits (the representative nearest 0), duplicates
/// (singular branches that merge) removed. Empty when the pose is out of reach or every branch
/// falls outside the limits. Allocation apart, about 1-2 µs.
/// @throws std::invalid_argument when the model lacks the UR geometry
///   (RobotModel::has_ur_geometry) or X_BT is not a finite rigid transform.
std::vector<JointVector> AnalyticIk(const RobotModel& model, const Eigen::Isometry3d& X_BT);

/// The analytic solution nearest (Euclidean distance in joint space) to `q_current`, each joint
/// shifted by 2π turns within its limits to be closest to the current one; q6 at a wrist
/// singularity keeps the current q6. Empty when no branch reaches X_BT within the limits.
/// @throws std::invalid_argument as AnalyticIk, or when q_current is not finite.
std::optional<JointVector> NearestAnalyticIk(const RobotModel& model, const Eigen::Isometry3d& X_BT,
                                             const JointVector& q_current);

/// The allocation-free core of both: writes up to 8 verified solutions (wrapped to [−π, π) first,
/// then into the limits near `q_ref`) and returns how many. `q_ref[5]` is the q6 used at a wrist
/// singularity. No argument checks (the callers do them).
int AnalyticIkBranches(const RobotModel& model, const Eigen::Isometry3d& X_BT, const JointVector& q_ref,
                       std::array<JointVector, 8>* solutions);

}  // namespace graspkit
