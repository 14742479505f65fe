#include "graspkit/sim/grasp_trial.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "graspkit/core/error.h"

namespace graspkit::sim {

using Eigen::Isometry3d;
using Eigen::Vector3d;

void GraspTrialParams::Validate() const {
  motion.Validate();
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0; };
  GRASPKIT_CHECK_ARG(positive(approach_height_m), "approach height must be > 0, got ", approach_height_m);
  GRASPKIT_CHECK_ARG(non_negative(grasp_depth_m), "grasp depth must be >= 0, got ", grasp_depth_m);
  GRASPKIT_CHECK_ARG(non_negative(fingertip_clearance_m), "fingertip clearance must be >= 0, got ",
                     fingertip_clearance_m);
  GRASPKIT_CHECK_ARG(non_negative(opening_margin_m), "opening margin must be >= 0, got ", opening_margin_m);
  GRASPKIT_CHECK_ARG(non_negative(settle_before_close_s), "settle time must be >= 0, got ",
                     settle_before_close_s);
  GRASPKIT_CHECK_ARG(positive(close_duration_s), "close duration must be > 0, got ", close_duration_s);
  GRASPKIT_CHECK_ARG(positive(lift_height_m), "lift height must be > 0, got ", lift_height_m);
  GRASPKIT_CHECK_ARG(non_negative(hold_s), "hold time must be >= 0, got ", hold_s);
  GRASPKIT_CHECK_ARG(positive(success_lift_m), "success lift must be > 0, got ", success_lift_m);
  GRASPKIT_CHECK_ARG(log_every_steps >= 1, "log_every_steps must be >= 1, got ", log_every_steps);
}

const char* ToString(TrialOutcome outcome) {
  switch (outcome) {
    case TrialOutcome::kSuccess:
      return "success";
    case TrialOutcome::kMissed:
      return "missed";
    case TrialOutcome::kDropped:
      return "dropped";
    case TrialOutcome::kUnreachable:
      return "unreachable";
  }
  return "unknown";
}

GraspTrialResult RunGraspTrial(Scene& scene, int object, const GripperPose& pose, const GraspTrialParams& p,
                               const TrialObserver& observer) {
  p.Validate();
  GRASPKIT_CHECK_ARG(object >= 0 && object < scene.num_objects(), "object index ", object,
                     " out of range (the scene has ", scene.num_objects(), " objects)");
  GRASPKIT_CHECK_ARG(pose.X_BG.matrix().allFinite(), "gripper pose is not finite");
  const Vector3d approach = pose.X_BG.linear().col(2);
  GRASPKIT_CHECK_ARG(approach.z() < -0.5, "the grasp must approach from above (z_G · z_B < -0.5), got ",
                     approach.z());
  const RobotModel& robot = scene.robot();
  GraspTrialResult r;
  const JointVector q0 = scene.ArmPositions();

  // The approach, planned as for the real arm: the tool centre point T's target axes are G's.
  motion::GraspPlanParams plan_params;
  plan_params.approach_height_m = p.approach_height_m;
  plan_params.grasp_depth_m = p.grasp_depth_m;
  plan_params.table_z_m = scene.platform_top_z();
  plan_params.fingertip_clearance_m = p.fingertip_clearance_m;
  plan_params.tcp_to_fingertip_m = scene.tcp_to_fingertip_m();
  plan_params.check_descent = false;  // the descent below is the trajectory itself
  plan_params.motion = p.motion;
  const motion::GraspPlan plan = motion::PlanGrasp(robot, pose, q0, plan_params);
  if (!plan) {
    r.outcome = TrialOutcome::kUnreachable;
    r.message = plan.reason;
    return r;
  }
  const Isometry3d& X_grasp = plan.X_BT_grasp;
  motion::JointTrajectory traj(q0);
  traj.AddJointMove(plan.q_pre, p.motion);
  if (auto err = traj.AddStraightMove(robot, X_grasp, p.motion)) {
    r.outcome = TrialOutcome::kUnreachable;
    r.message = "cannot descend to the grasp at " + motion::PositionText(X_grasp.translation()) + ": " + *err;
    return r;
  }
  r.q_grasp = traj.end();
  const double t_close = traj.duration() + p.settle_before_close_s;
  traj.AddHold(p.settle_before_close_s + p.close_duration_s);
  if (p.lift) {
    Isometry3d X_lift = X_grasp;
    X_lift.translation().z() += p.lift_height_m;
    if (auto err = traj.AddStraightMove(robot, X_lift, p.motion)) {
      r.outcome = TrialOutcome::kUnreachable;
      r.message = "cannot lift from " + motion::PositionText(X_grasp.translation()) + ": " + *err;
      return r;
    }
  }
  const double t_hold = traj.duration();
  traj.AddHold(p.hold_s);

  // Run it.
  scene.OpenGripper(std::min(scene.max_opening_m(), pose.opening_m + p.opening_margin_m));
  const double z0 = scene.ObjectCom(object).z();
  const int warnings0 = scene.WarningCount();
  const double dt = scene.timestep();
  const int steps = static_cast<int>(std::ceil(traj.duration() / dt - 1e-9));
  r.log.reserve(steps / p.log_every_steps + 1);
  r.min_lift_during_hold_m = 1e9;
  double max_lift_during_hold = -1e9;
  bool closing = false;
  JointVector q, qd;
  double observer_s = 0.0;
  const auto wall0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    if (!closing && t >= t_close) {
      closing = true;
      r.close_start_s = t;
      r.tcp_error_at_grasp_m = (scene.ToolPose().translation() - X_grasp.translation()).norm();
      scene.CloseGripper();
    }
    traj.Sample(t + dt, &q, &qd);
    scene.Step(q, qd);
    if (k % p.log_every_steps == 0) r.log.push_back({t + dt, scene.PlatformWrench()});
    if (t + dt >= t_hold) {
      const double lift = scene.ObjectCom(object).z() - z0;
      r.min_lift_during_hold_m = std::min(r.min_lift_during_hold_m, lift);
      max_lift_during_hold = std::max(max_lift_during_hold, lift);
    }
    if (observer) {
      const auto before = std::chrono::steady_clock::now();
      observer(scene, t + dt);
      observer_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
    }
  }
  r.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() - observer_s;
  r.physics_steps = steps;
  r.end_s = steps * dt;
  r.lift_m = scene.ObjectCom(object).z() - z0;
  r.mujoco_warnings = scene.WarningCount() - warnings0;
  if (r.min_lift_during_hold_m > 1e8) r.min_lift_during_hold_m = r.lift_m;

  if (!p.lift) {
    // Gripping in place: success when the fingers stopped on the object.
    const bool gripped = scene.GripperOpening() > 0.002;
    r.outcome = gripped ? TrialOutcome::kSuccess : TrialOutcome::kMissed;
    if (!gripped) r.message = "the fingers closed on nothing";
  } else if (r.min_lift_during_hold_m >= p.success_lift_m) {
    r.outcome = TrialOutcome::kSuccess;
  } else if (max_lift_during_hold >= p.success_lift_m) {
    r.outcome = TrialOutcome::kDropped;
    std::ostringstream os;
    os << "lifted but slipped during the hold (lowest rise " << r.min_lift_during_hold_m << " m)";
    r.message = os.str();
  } else {
    r.outcome = TrialOutcome::kMissed;
    std::ostringstream os;
    os << "the object rose only " << r.lift_m << " m";
    r.message = os.str();
  }
  return r;
}

TorqueStats ZTorqueStats(const std::vector<WrenchSample>& log, double from_s) {
  TorqueStats s;
  int n = 0;
  double sum = 0;
  for (const WrenchSample& w : log) {
    if (w.t < from_s) continue;
    const double mz = std::abs(w.wrench.torque_Nm.z());
    s.peak_abs_mz_nm = std::max(s.peak_abs_mz_nm, mz);
    sum += mz;
    ++n;
  }
  s.mean_abs_mz_nm = n ? sum / n : 0.0;
  return s;
}

}  // namespace graspkit::sim
