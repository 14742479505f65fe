#pragma once
/// @file
/// Smooth time-parameterised joint trajectories for the grasp motion (start → above the grasp
/// → grasp → lift): joint-space moves and straight tool moves, each a quintic in time with zero
/// velocity and acceleration at both ends, and holds.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit::motion {

/// Speed limits that set the duration of a move.
struct MotionLimits {
  double joint_speed_radps = 1.5;    ///< Peak joint speed of a joint move. @pre > 0.
  double joint_accel_radps2 = 3.0;   ///< Peak joint acceleration of a joint move. @pre > 0.
  double linear_speed_mps = 0.15;    ///< Peak tool speed of a straight move. @pre > 0.
  double angular_speed_radps = 1.0;  ///< Peak tool turn rate of a straight move. @pre > 0.
  double min_duration_s = 0.2;       ///< Shortest move. @pre ≥ 0.
  /// Straight moves: IK is solved every this many seconds and interpolated in between. @pre > 0.
  double sample_period_s = 0.01;
  /// A straight move fails when one IK sample jumps by more than this on some joint (a branch
  /// change). @pre > 0.
  double max_joint_step_rad = 0.25;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// The quintic time scaling s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on τ ∈ [0, 1] and its derivative.
double QuinticScaling(double tau);
double QuinticScalingRate(double tau);

/// A piecewise trajectory q(t), t ≥ 0, continuous in position and velocity; it holds its last
/// configuration after its end.
class JointTrajectory {
 public:
  explicit JointTrajectory(const JointVector& q_start);

  /// A joint-space quintic to `q_goal`, as long as the slowest joint needs under the limits.
  /// @returns the move's duration, seconds.
  double AddJointMove(const JointVector& q_goal, const MotionLimits& limits);

  /// A straight tool move from the current end's tool pose to `X_BT_goal` (position linear,
  /// orientation along the shortest rotation), quintic in time; IK (nearest branch) at every
  /// sample. Leaves the trajectory unchanged and returns an error message when some sample has
  /// no IK solution or needs a branch jump.
  /// @returns empty on success, else why the move is impossible.
  std::optional<std::string> AddStraightMove(const RobotModel& robot, const Eigen::Isometry3d& X_BT_goal,
                                             const MotionLimits& limits);

  /// Stays at the current end for `duration_s`. @pre duration_s ≥ 0.
  void AddHold(double duration_s);

  /// Total duration, seconds.
  double duration() const { return duration_; }
  /// The configuration at the end.
  const JointVector& end() const { return end_; }

  /// Position and velocity at time t (clamped to [0, duration]).
  void Sample(double t, JointVector* q, JointVector* qd) const;

 private:
  struct Segment {
    double t0 = 0, T = 0;
    JointVector q0 = JointVector::Zero(), q1 = JointVector::Zero();
    std::vector<JointVector> samples;  // straight moves: q at t0 + k·dt
    double dt = 0;
  };
  std::vector<Segment> segments_;
  JointVector end_;
  double duration_ = 0;
};

}  // namespace graspkit::motion
