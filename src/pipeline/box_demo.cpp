#include "graspkit/pipeline/box_demo.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "graspkit/core/rotated_iou.h"
#include "graspkit/core/text.h"
#include "graspkit/vision/draw.h"
#include "graspkit/vision/image_io.h"

namespace graspkit {

BoxDemoResult RunBoxDemo(const BoxDemoParams& p) {
  GRASPKIT_CHECK_ARG(std::isfinite(p.tool_m) && p.tool_m >= 0 && p.tool_m <= 0.5,
                     "tool offset must be in [0, 0.5] m, got ", p.tool_m);
  BoxDemoResult r;
  r.robot = p.robot;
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

std::string FormatBoxDemoReport(const BoxDemoResult& r) {
  const SyntheticScene& scene = r.scene;
  std::string out = "graspkit demo: a box on a table seen by an overhead RGB-D camera (640x480, built in)\n";
  if (r.source == "detector") {
    Appendf(&out, "detector             %s, %.0f ms (the first detection of a process)\n", r.describe.c_str(),
            r.detect_ms);
    Appendf(&out,
            "reference grasp      x %.1f  y %.1f  w %.1f  h %.1f  theta %.1f  (detected: centre %.1f px, angle "
            "%.1f deg away, IoU %.2f)\n",
            scene.grasp.x, scene.grasp.y, scene.grasp.w, scene.grasp.h, RadToDeg(scene.grasp.theta),
            r.centre_offset_px, r.angle_to_reference_deg, r.iou_with_reference);
  }
  out += FormatGripperPose(*r.object.grasp, *r.object.pose);
  if (r.source == "reference") out += "                     (the scene's reference grasp)\n";
  const Eigen::Vector3d& t = scene.X_BO.translation();
  Appendf(&out, "true box top centre  %.4f %.4f %.4f  (error %.2e m)\n", t.x(), t.y(), t.z(), r.position_error_m);
  Appendf(&out, "%s joints (deg)     ", r.robot.c_str());
  const JointVector& q = r.object.plan->q_grasp;
  for (int i = 0; i < 6; ++i) Appendf(&out, " %.2f", RadToDeg(q[i]));
  Appendf(&out,
          "  (at the grasp, %.3f m past the seen surface; pre-grasp %.2f m above; nearest of %d closed-form "
          "branches to the home pose)\n",
          r.params.plan.grasp_depth_m, r.params.plan.approach_height_m, r.ik_branches);
  return out;
}

nlohmann::json BoxDemoToJson(const BoxDemoResult& r) {
  const auto joints = [](const JointVector& q) { return std::vector<double>(q.data(), q.data() + 6); };
  nlohmann::json j = GripperPoseToJson(*r.object.pose);
  j["grasp"] = GraspToJson(*r.object.grasp);
  j["grasp_source"] = r.source;
  j["reference_grasp"] = GraspToJson(r.scene.grasp);
  if (r.source == "detector") {
    j["detector"] = {{"model", r.model.string()},
                     {"describe", r.describe},
                     {"grasps", r.grasps},
                     {"ms", r.detect_ms},
                     {"iou_with_reference", r.iou_with_reference},
                     {"angle_to_reference_deg", r.angle_to_reference_deg},
                     {"centre_offset_px", r.centre_offset_px}};
  }
  const Eigen::Vector3d& t = r.scene.X_BO.translation();
  j["true_p_BG_m"] = {t.x(), t.y(), t.z()};
  j["position_error_m"] = r.position_error_m;
  j["robot"] = r.robot;
  j["q_rad"] = joints(r.object.plan->q_grasp);
  j["q_pre_rad"] = joints(r.object.plan->q_pre);
  j["ik_branches"] = r.ik_branches;
  return j;
}

void WriteBoxDemoFolder(const BoxDemoResult& r, const std::filesystem::path& dir) {
  cv::Mat drawn = r.scene.rgb.clone();
  DrawGrasps(drawn, {*r.object.grasp});
  WriteImageAtomic(dir / "r.png", r.scene.rgb);
  WriteImageAtomic(dir / "d.tiff", r.scene.depth);
  WriteImageAtomic(dir / "grasp.png", drawn);
  WriteFileAtomic(dir / "camera.json", IntrinsicsToJson(r.scene.camera).dump(2) + "\n");
  WriteFileAtomic(dir / "X_BC.json", HandEyeToJson(r.scene.X_BC).dump(2) + "\n");
}

}  // namespace graspkit
