#include "graspkit/pipeline/box_demo.h"

#include <cmath>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "graspkit/core/rotated_iou.h"

namespace graspkit {

BoxDemoResult RunBoxDemo(const BoxDemoParams& p) {
  GRASPKIT_CHECK_ARG(std::isfinite(p.tool_m) && p.tool_m >= 0 && p.tool_m <= 0.5,
                     "tool offset must be in [0, 0.5] m, got ", p.tool_m);
  BoxDemoResult r;
  r.scene = MakeSyntheticScene();
  // The arm: the tool frame T is the gripper frame G (z = approach), tool_m beyond the flange.
  Eigen::Isometry3d X_FT = Eigen::Isometry3d::Identity();
  X_FT.translation().z() = p.tool_m;
  PipelineInput input;
  input.bgr = r.scene.rgb;
  input.depth = r.scene.depth;
  input.camera = r.scene.camera;
  input.X_BC = r.scene.X_BC;
  input.robot = RobotModel::FromName(p.robot).WithTool(X_FT);
  input.q_current = motion::HomeJoints();
  r.params.model = p.model;
  r.params.plan.table_z_m = 0.0;  // the scene's table is the base frame's z = 0 plane
  const Grasp& truth = r.scene.grasp;
#ifdef GRASPKIT_PIPELINE_HAS_DETECTOR
  const bool reference = p.reference;
#else
  // Built without the detector: the demo shows the rest of the chain on the reference grasp.
  GRASPKIT_CHECK_ARG(p.model.empty(), "the demo's detector: this graspkit was built without it, so no model ",
                     p.model.string());
  const bool reference = true;
#endif
  if (reference) {
    r.source = "reference";
    r.object = PlanImageGrasp(truth, input, r.params);
  }
#ifdef GRASPKIT_PIPELINE_HAS_DETECTOR
  if (!reference) {
    GraspPipeline pipeline(r.params);
    const PipelineResult run = pipeline.Run(input);
    r.object = run.objects.front();
    GRASPKIT_CHECK_DATA(r.object.grasp.has_value(), "the detector (", pipeline.model().string(),
                        ") found no grasp in the demo image");
    r.source = "detector";
    r.model = pipeline.model();
    r.describe = pipeline.Describe();
    r.grasps = run.ranked.size();
    r.detect_ms = run.detection.total_ms;
    const Grasp& g = *r.object.grasp;
    r.iou_with_reference = RotatedIoU(g, truth);
    r.angle_to_reference_deg = RadToDeg(GraspAngleDistance(g.theta, truth.theta));
    r.centre_offset_px = std::hypot(g.x - truth.x, g.y - truth.y);
  }
#endif
  GRASPKIT_CHECK_DATA(r.object.pose.has_value(), "the demo grasp has no pose: ", r.object.reason);
  GRASPKIT_CHECK_DATA(static_cast<bool>(r.object), "the demo grasp is out of the ", p.robot, "'s reach: ",
                      r.object.reason);
  r.position_error_m = (r.object.pose->X_BG.translation() - r.scene.X_BO.translation()).norm();
  r.ik_branches = static_cast<int>(AnalyticIk(*input.robot, r.object.plan->X_BT_grasp).size());
  return r;
}

}  // namespace graspkit
