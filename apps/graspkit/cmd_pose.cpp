// graspkit pose / graspkit demo: an image grasp → the gripper pose in the robot base frame.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/core/rotated_iou.h"
#include "graspkit/core/rotation.h"
#include "graspkit/vision/draw.h"
#include "graspkit/vision/image_view.h"
#include "graspkit/vision/synthetic_scene.h"
#include "graspkit/motion/grasp_plan.h"
#include "graspkit/pipeline/box_demo.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/model_lookup.h"
#endif

namespace graspkit::cli {
namespace {

Grasp ParseGraspArg(const std::string& text) {
  const std::vector<double> v = ParseNumbers(text, "--grasp", 5, "\"x y w h theta_deg\"");
  const Grasp g{v[0], v[1], v[2], v[3], WrapHalfPi(DegToRad(v[4]))};
  if (!(g.w > 0 && g.h > 0)) throw UsageError("--grasp: w and h must be > 0, got \"" + text + "\"");
  return g;
}

void PrintPoseText(const Grasp& g, const GripperPose& pose) {
  const Eigen::Vector3d& p = pose.X_BG.translation();
  const Eigen::Vector3d rpy = RpyFromRotation(pose.X_BG.linear());
  std::printf("grasp (px, deg)      x %.1f  y %.1f  w %.1f  h %.1f  theta %.1f\n", g.x, g.y, g.w, g.h,
              RadToDeg(g.theta));
  std::printf("depth at centre      %.4f m (median of %d valid pixels)\n", pose.depth_m, pose.depth_valid_pixels);
  std::printf("p_BG (m)             %.4f %.4f %.4f\n", p.x(), p.y(), p.z());
  std::printf("rpy_BG (deg)         %.2f %.2f %.2f\n", RadToDeg(rpy.x()), RadToDeg(rpy.y()), RadToDeg(rpy.z()));
  std::printf("opening / jaw (m)    %.4f / %.4f\n", pose.opening_m, pose.jaw_m);
}

}  // namespace

void RegisterPose(CLI::App& app) {
  auto* cmd = app.add_subcommand("pose", "Map an image grasp to the gripper pose in the robot base frame (eqs 2-6)");
  struct Opts {
    std::string grasp, depth, camera, hand_eye;
    double depth_scale = 0.0;  // 0: not given
    int window = 3;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--grasp", o->grasp, "\"x y w h theta_deg\": centre, opening, jaw (pixels), angle (degrees)")
      ->required();
  cmd->add_option("--depth", o->depth, "Depth image: float32 TIFF in metres, or 16-bit PNG (with --depth-scale)")
      ->required();
  AddDepthScaleOption(cmd, o->depth_scale);
  cmd->add_option("--camera", o->camera, "Intrinsics JSON {fx, fy, cx, cy, width, height[, distortion]}")
      ->required();
  cmd->add_option("--hand-eye", o->hand_eye, "Hand-eye JSON: X_BC as a 4x4 (camera in base)")->required();
  cmd->add_option("--window", o->window, "Half-size of the median depth window, pixels")
      ->check(IntRange(0, 50));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const Grasp g = ParseGraspArg(o->grasp);
    const CameraIntrinsics K = IntrinsicsFromJson(ReadJsonFile(o->camera));
    const Eigen::Isometry3d X_BC = HandEyeFromJson(ReadJsonFile(o->hand_eye));
    const cv::Mat depth = ReadCameraDepth(o->depth, K, o->depth_scale);
    if (g.x < 0 || g.x > K.width - 1 || g.y < 0 || g.y > K.height - 1) {
      throw UsageError("--grasp centre (" + std::to_string(g.x) + ", " + std::to_string(g.y) +
                       ") lies outside the " + std::to_string(K.width) + "x" + std::to_string(K.height) + " image");
    }
    DepthWindowParams window;
    window.half_window_px = o->window;
    const GripperPose pose = GraspToBase(g, ViewOfDepth(depth), K, X_BC, window);
    if (o->json) {
      nlohmann::json j = GripperPoseToJson(pose);
      j["grasp"] = GraspToJson(g);
      PrintJson(j);
    } else {
      PrintPoseText(g, pose);
    }
  });
}

// `graspkit demo --box` (registered in cmd_demo.cpp): a box on a table seen by an overhead RGB-D
// camera, the detector's (or the reference) grasp mapped to the base frame, and the joints.
void RunBoxDemoCommand(const BoxDemoOpts& opts) {
  const BoxDemoOpts* o = &opts;
  if (!o->out_dir.empty()) PrepareOutputFolder("-o", o->out_dir);
#ifndef GRASPKIT_HAS_NETS
  if (!o->model.empty()) throw UsageError("--model: this graspkit was built without the detector");
#endif
  BoxDemoParams params;
  params.robot = o->robot;
  params.tool_m = o->tool_m;
  params.reference = o->reference;
#ifdef GRASPKIT_HAS_NETS
  if (!o->reference) params.model = nets::ResolveModelPath(o->model);
#endif
  const BoxDemoResult demo = RunBoxDemo(params);
  const SyntheticScene& scene = demo.scene;
  const Grasp& grasp = *demo.object.grasp;
  const GripperPose& pose = *demo.object.pose;
  const motion::GraspPlan& plan = *demo.object.plan;
  const JointVector& q = plan.q_grasp;
  if (!o->out_dir.empty()) {
    const std::filesystem::path dir(o->out_dir);
    cv::Mat drawn = scene.rgb.clone();
    DrawGrasps(drawn, {grasp});
    WriteImageAtomic(dir / "r.png", scene.rgb);
    WriteImageAtomic(dir / "d.tiff", scene.depth);
    WriteImageAtomic(dir / "grasp.png", drawn);
    WriteTextFileAtomic(dir / "camera.json", IntrinsicsToJson(scene.camera).dump(2) + "\n");
    WriteTextFileAtomic(dir / "X_BC.json", HandEyeToJson(scene.X_BC).dump(2) + "\n");
  }
  if (o->json) {
    nlohmann::json j = GripperPoseToJson(pose);
    j["grasp"] = GraspToJson(grasp);
    j["grasp_source"] = demo.source;
    j["reference_grasp"] = GraspToJson(scene.grasp);
    if (demo.source == "detector") {
      j["detector"] = {{"model", demo.model.string()},
                       {"describe", demo.describe},
                       {"grasps", demo.grasps},
                       {"ms", demo.detect_ms},
                       {"iou_with_reference", demo.iou_with_reference},
                       {"angle_to_reference_deg", demo.angle_to_reference_deg},
                       {"centre_offset_px", demo.centre_offset_px}};
    }
    j["true_p_BG_m"] = {scene.X_BO.translation().x(), scene.X_BO.translation().y(), scene.X_BO.translation().z()};
    j["position_error_m"] = demo.position_error_m;
    j["robot"] = o->robot;
    j["q_rad"] = JointsJson(q);
    j["q_pre_rad"] = JointsJson(plan.q_pre);
    j["ik_branches"] = demo.ik_branches;
    PrintJson(j);
    return;
  }
  std::printf("graspkit demo: a box on a table seen by an overhead RGB-D camera (640x480, built in)\n");
  if (demo.source == "detector") {
    std::printf("detector             %s, %.0f ms (the first detection of a process)\n", demo.describe.c_str(),
                demo.detect_ms);
    std::printf("reference grasp      x %.1f  y %.1f  w %.1f  h %.1f  theta %.1f  (detected: centre %.1f px, "
                "angle %.1f deg away, IoU %.2f)\n",
                scene.grasp.x, scene.grasp.y, scene.grasp.w, scene.grasp.h, RadToDeg(scene.grasp.theta),
                demo.centre_offset_px, demo.angle_to_reference_deg, demo.iou_with_reference);
  }
  PrintPoseText(grasp, pose);
  if (demo.source == "reference") std::printf("                     (the scene's reference grasp)\n");
  const Eigen::Vector3d& t = scene.X_BO.translation();
  std::printf("true box top centre  %.4f %.4f %.4f  (error %.2e m)\n", t.x(), t.y(), t.z(), demo.position_error_m);
  std::printf("%s joints (deg)     ", o->robot.c_str());
  for (int i = 0; i < 6; ++i) std::printf(" %.2f", RadToDeg(q[i]));
  std::printf("  (at the grasp, %.3f m past the seen surface; pre-grasp %.2f m above; nearest of %d closed-form "
              "branches to the home pose)\n",
              demo.params.plan.grasp_depth_m, demo.params.plan.approach_height_m, demo.ik_branches);
  if (!o->out_dir.empty()) std::printf("wrote r.png d.tiff grasp.png camera.json X_BC.json to %s\n", o->out_dir.c_str());
}

}  // namespace graspkit::cli
