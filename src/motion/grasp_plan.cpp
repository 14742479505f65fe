#include "graspkit/motion/grasp_plan.h"

#include <cmath>
#include <optional>
#include <sstream>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/analytic_ik.h"

namespace graspkit::motion {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

GraspPlan Failed(GraspPlan plan, GraspPlanStatus status, std::string reason) {
  plan.status = status;
  plan.reason = std::move(reason);
  return plan;
}

}  // namespace

std::string PositionText(const Eigen::Vector3d& p) {
  std::ostringstream os;
  os.precision(3);
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ") m";
  return os.str();
}

void GraspPlanParams::Validate() const {
  motion.Validate();
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0; };
  GRASPKIT_CHECK_ARG(std::isfinite(approach_height_m) && approach_height_m > 0, "approach height must be > 0, got ",
                     approach_height_m);
  GRASPKIT_CHECK_ARG(non_negative(grasp_depth_m), "grasp depth must be >= 0, got ", grasp_depth_m);
  GRASPKIT_CHECK_ARG(!std::isnan(table_z_m) && table_z_m < std::numeric_limits<double>::infinity(),
                     "table height must be finite or -inf, got ", table_z_m);
  GRASPKIT_CHECK_ARG(non_negative(fingertip_clearance_m), "fingertip clearance must be >= 0, got ",
                     fingertip_clearance_m);
  GRASPKIT_CHECK_ARG(non_negative(tcp_to_fingertip_m), "tool-to-fingertip distance must be >= 0, got ",
                     tcp_to_fingertip_m);
}

const char* ToString(GraspPlanStatus status) {
  switch (status) {
    case GraspPlanStatus::kOk:
      return "ok";
    case GraspPlanStatus::kNotFromAbove:
      return "not_from_above";
    case GraspPlanStatus::kOutOfReach:
      return "out_of_reach";
    case GraspPlanStatus::kOutOfJointLimits:
      return "out_of_joint_limits";
    case GraspPlanStatus::kUnreachable:
      return "unreachable";
    case GraspPlanStatus::kNoDescent:
      return "no_descent";
  }
  return "unknown";
}

JointVector HomeJoints() {
  JointVector q;
  q << 0, -kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0;
  return q;
}

GraspPlan PlanGrasp(const RobotModel& robot, const GripperPose& pose, const JointVector& q_current,
                    const GraspPlanParams& p) {
  p.Validate();
  GRASPKIT_CHECK_ARG(pose.X_BG.matrix().allFinite(), "gripper pose is not finite");
  GRASPKIT_CHECK_ARG(q_current.allFinite(), "current joints are not finite");
  GraspPlan plan;
  const Vector3d approach = pose.X_BG.linear().col(2);
  if (!(approach.z() < -0.5)) {
    std::ostringstream os;
    os << "the grasp must approach from above (z_G . z_B < -0.5), got " << approach.z();
    return Failed(plan, GraspPlanStatus::kNotFromAbove, os.str());
  }

  // The grasp target: beyond the seen point along the approach, raised to keep the fingertips
  // clear of the table.
  Isometry3d X_grasp = pose.X_BG;
  X_grasp.translation() += p.grasp_depth_m * approach;
  const double z_min = p.table_z_m + p.fingertip_clearance_m + p.tcp_to_fingertip_m;
  if (X_grasp.translation().z() < z_min) {
    X_grasp.translation().z() = z_min;
    plan.raised = true;
  }

  // θ and θ + π: keep the one whose pre-grasp IK is nearer the current joints.
  std::optional<JointVector> q_pre;
  Isometry3d X_pre = X_grasp;
  const Eigen::Matrix3d R_grasp = X_grasp.linear();
  for (const double flip : {0.0, kPi}) {
    if (flip != 0.0 && !p.allow_flip) break;
    Isometry3d X_up = X_grasp;
    X_up.linear() = R_grasp * Eigen::AngleAxisd(flip, Vector3d::UnitZ()).toRotationMatrix();
    X_up.translation() -= p.approach_height_m * approach;
    const std::optional<JointVector> q = NearestAnalyticIk(robot, X_up, q_current);
    if (q && (!q_pre || (*q - q_current).norm() < (*q_pre - q_current).norm())) {
      q_pre = q;
      X_pre = X_up;
      plan.flipped = flip != 0.0;
    }
  }
  const Vector3d p_pre = X_grasp.translation() - p.approach_height_m * approach;
  if (!q_pre) {
    plan.X_BT_pre.translation() = p_pre;
    plan.X_BT_pre.linear() = R_grasp;
    plan.X_BT_grasp = X_grasp;
    // Why: beyond the reach bound, or reachable only outside the joint limits, or neither.
    if (p_pre.norm() > robot.reach_bound_m()) {
      return Failed(plan, GraspPlanStatus::kOutOfReach,
                    "the pre-grasp pose at " + PositionText(p_pre) + " is beyond the " + robot.name() + "'s reach");
    }
    const JointVector wide = JointVector::Constant(2 * kPi);  // the widest range a model may have
    const RobotModel unlimited = robot.WithLimits(-wide, wide);
    Isometry3d X_up = X_grasp;
    X_up.translation() = p_pre;
    if (!AnalyticIk(unlimited, X_up).empty()) {
      return Failed(plan, GraspPlanStatus::kOutOfJointLimits,
                    "the pre-grasp pose at " + PositionText(p_pre) + " is reachable only outside the " + robot.name() +
                        "'s joint limits");
    }
    return Failed(plan, GraspPlanStatus::kUnreachable, "no IK solution for the pre-grasp pose at " + PositionText(p_pre));
  }
  X_grasp.linear() = X_pre.linear();
  plan.X_BT_pre = X_pre;
  plan.X_BT_grasp = X_grasp;
  plan.q_pre = *q_pre;
  if (p.check_descent) {
    JointTrajectory descent(*q_pre);
    if (auto err = descent.AddStraightMove(robot, X_grasp, p.motion)) {
      return Failed(plan, GraspPlanStatus::kNoDescent,
                    "cannot descend to the grasp at " + PositionText(X_grasp.translation()) + ": " + *err);
    }
    plan.q_grasp = descent.end();
  } else {
    const std::optional<JointVector> q = NearestAnalyticIk(robot, X_grasp, *q_pre);
    if (!q) {
      return Failed(plan, GraspPlanStatus::kUnreachable,
                    "no IK solution for the grasp pose at " + PositionText(X_grasp.translation()));
    }
    plan.q_grasp = *q;
  }
  plan.status = GraspPlanStatus::kOk;
  return plan;
}

}  // namespace graspkit::motion
