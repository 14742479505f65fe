#pragma once
/// @file
/// Grasp planning: from a gripper pose in the robot base frame (graspkit/core/grasp_pose.h,
/// eqs 2-6) to the arm's pre-grasp and grasp joints (SPEC §6-§7). Eigen only: the demo, the
/// pipeline (`graspkit detect`) and the MuJoCo trials all plan through this one function.
///
/// Frames: B robot base, G the gripper frame of GripperPose (origin at the seen grasp point,
/// z_G the approach, x_G the closing direction), T the robot's tool centre point, whose target
/// axes are G's. The pre-grasp pose is the grasp pose moved back along the approach.

#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "graspkit/core/grasp_pose.h"
#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/motion/trajectory.h"

namespace graspkit::motion {

/// How a grasp is approached.
struct GraspPlanParams {
  double approach_height_m = 0.10;  ///< Pre-grasp: this far back along the approach axis. @pre > 0.
  /// The tool centre point goes this far beyond the seen surface point along the approach. @pre ≥ 0.
  double grasp_depth_m = 0.015;
  /// The table top's height in B. Grasp targets whose fingertips would come closer to it than
  /// `fingertip_clearance_m` are raised. −∞: no table.
  double table_z_m = -std::numeric_limits<double>::infinity();
  double fingertip_clearance_m = 0.003;  ///< @pre ≥ 0.
  /// How far the fingertips reach below the tool centre point along the approach. @pre ≥ 0.
  double tcp_to_fingertip_m = 0.0;
  /// θ and θ + π are the same parallel-jaw grasp: try both and keep the one whose pre-grasp
  /// joints are nearer the current joints.
  bool allow_flip = true;
  /// Also check that the straight descent from the pre-grasp to the grasp pose has IK at every
  /// sample without a branch jump (the motion the arm will run), and take q_grasp from its end.
  bool check_descent = true;
  MotionLimits motion;  ///< The descent's sampling (sample_period_s, max_joint_step_rad).

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Why a plan failed.
enum class GraspPlanStatus {
  kOk,
  kNotFromAbove,      ///< The approach does not point downwards (z_G · z_B ≥ −0.5).
  kOutOfReach,        ///< The pre-grasp position lies beyond the arm's reach.
  kOutOfJointLimits,  ///< Closed-form IK reaches the pose, but only outside the joint limits.
  kUnreachable,       ///< No IK solution for the pre-grasp pose.
  kNoDescent,         ///< No continuous straight descent from the pre-grasp to the grasp.
};
/// "ok", "not_from_above", "out_of_reach", "out_of_joint_limits", "unreachable", "no_descent".
const char* ToString(GraspPlanStatus status);

/// A planned grasp.
struct GraspPlan {
  GraspPlanStatus status = GraspPlanStatus::kUnreachable;
  std::string reason;                                        ///< Empty when ok; else one line why.
  Eigen::Isometry3d X_BT_pre = Eigen::Isometry3d::Identity();    ///< Pre-grasp tool pose.
  Eigen::Isometry3d X_BT_grasp = Eigen::Isometry3d::Identity();  ///< Grasp tool pose.
  JointVector q_pre = JointVector::Zero();    ///< IK of X_BT_pre, the branch nearest q_current.
  JointVector q_grasp = JointVector::Zero();  ///< IK of X_BT_grasp, continuing from q_pre.
  bool flipped = false;    ///< Whether θ + π was taken (the tool turned half a turn about z_G).
  bool raised = false;     ///< Whether the grasp target was raised to keep the table clearance.
  explicit operator bool() const { return status == GraspPlanStatus::kOk; }
};

/// Plans the grasp of `pose` for `robot` (its tool frame is T), starting from `q_current`.
/// Expected failures (out of reach, joint limits, no descent) come back as the plan's status.
/// @throws std::invalid_argument for bad parameters, a non-finite pose, or `q_current` that is
///   not finite; as AnalyticIk when the robot lacks the UR geometry.
GraspPlan PlanGrasp(const RobotModel& robot, const GripperPose& pose, const JointVector& q_current,
                    const GraspPlanParams& params = {});

/// "(x, y, z) m" with 3 significant digits, for messages that name a target position.
std::string PositionText(const Eigen::Vector3d& p);

/// The UR arms' usual start: shoulder lifted, elbow bent, wrist pointing down
/// (0, −π/2, π/2, −π/2, −π/2, 0) rad.
JointVector HomeJoints();

}  // namespace graspkit::motion
