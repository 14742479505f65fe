#pragma once
/// @file
/// One simulated grasp (SPEC §7): a gripper pose in the base frame (from an image grasp through
/// the camera module, graspkit/core/grasp_pose.h) → IK → a smooth joint trajectory
/// (start → above the grasp → grasp → close → lift → hold) tracked by the arm's position
/// servos, with the platform's force/torque sensor logged at every physics step.

#include <functional>
#include <string>
#include <vector>

#include "graspkit/core/grasp_pose.h"
#include "graspkit/sim/scene.h"
#include "graspkit/motion/grasp_plan.h"
#include "graspkit/motion/trajectory.h"

namespace graspkit::sim {

/// How the grasp is carried out. The approach (pre-grasp offset, depth, clearance, the θ/θ + π
/// flip, the IK branch) is planned by graspkit::motion::PlanGrasp, as on the real arm.
struct GraspTrialParams {
  motion::MotionLimits motion;
  double approach_height_m = 0.10;  ///< Pre-grasp: this far back along the approach axis. @pre > 0.
  /// The pad centres go this far beyond the seen surface point along the approach. @pre ≥ 0.
  double grasp_depth_m = 0.015;
  /// The fingertips stay this far above the platform top (lower targets are raised). @pre ≥ 0.
  double fingertip_clearance_m = 0.003;
  /// On the way down the gripper is open this much wider than the grasp's opening. @pre ≥ 0.
  double opening_margin_m = 0.03;
  double settle_before_close_s = 0.2;  ///< Pause at the grasp pose before closing. @pre ≥ 0.
  double close_duration_s = 0.8;       ///< Time given to the fingers to close. @pre > 0.
  /// Lift the object (grasp-and-lift) or keep gripping in place (the torque experiment).
  bool lift = true;
  double lift_height_m = 0.10;   ///< @pre > 0.
  double hold_s = 1.0;           ///< Hold after the lift (or after closing without lift). @pre ≥ 0.
  double success_lift_m = 0.05;  ///< Success: the object stays at least this high for the hold.
  /// Keep one force/torque sample every this many physics steps. @pre ≥ 1.
  int log_every_steps = 1;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// What became of a grasp.
enum class TrialOutcome {
  kSuccess,      ///< Lifted ≥ success_lift_m and held there for hold_s (or: gripped, without lift).
  kMissed,       ///< The object did not come up with the gripper.
  kDropped,      ///< It came up but fell below success_lift_m during the hold.
  kUnreachable,  ///< No IK solution or no continuous straight path to a waypoint.
};

/// "success", "missed", "dropped", "unreachable".
const char* ToString(TrialOutcome outcome);

/// One sample of the platform sensor. t from the start of the trial, seconds.
struct WrenchSample {
  double t = 0.0;
  Wrench wrench;
};

/// The record of one grasp.
struct GraspTrialResult {
  TrialOutcome outcome = TrialOutcome::kMissed;
  std::string message;  ///< Why it failed (empty on success).
  double lift_m = 0.0;  ///< Rise of the object's centre of mass at the end, metres.
  double min_lift_during_hold_m = 0.0;
  double close_start_s = 0.0;  ///< When the fingers began to close (trial time).
  double end_s = 0.0;          ///< Duration of the trial, simulated seconds.
  /// Distance between the commanded and the simulated TCP when closing began, metres.
  double tcp_error_at_grasp_m = 0.0;
  double wall_time_s = 0.0;  ///< Wall-clock time of the physics loop, seconds.
  int physics_steps = 0;
  /// Simulation warnings MuJoCo raised (instability, contact buffer overflow).
  int mujoco_warnings = 0;
  JointVector q_grasp = JointVector::Zero();  ///< IK solution used at the grasp.
  std::vector<WrenchSample> log;

  explicit operator bool() const { return outcome == TrialOutcome::kSuccess; }
};

/// Called after every physics step of a trial with the trial time (to render frames, say).
using TrialObserver = std::function<void(Scene& scene, double t_s)>;

/// Runs one grasp of `object` (index in the scene) at the gripper pose `pose` (X_BG: origin at
/// the seen grasp point, z_G the approach, x_G the closing direction; θ and θ + π are the same
/// grasp, the one nearer the arm's wrist angle is used), starting from the arm's current state.
/// The wall time excludes the observer.
/// @throws std::invalid_argument for bad parameters, an object index out of range or a pose
///   whose approach does not point downwards.
GraspTrialResult RunGraspTrial(Scene& scene, int object, const GripperPose& pose,
                               const GraspTrialParams& params = {}, const TrialObserver& observer = {});

/// max |Mz| and mean |Mz| of the samples with t ≥ from_s, N·m.
struct TorqueStats {
  double peak_abs_mz_nm = 0.0;
  double mean_abs_mz_nm = 0.0;
};
TorqueStats ZTorqueStats(const std::vector<WrenchSample>& log, double from_s = 0.0);

}  // namespace graspkit::sim
