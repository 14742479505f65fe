// graspkit pose / graspkit demo --box: an image grasp → the gripper pose in the robot base frame.
#include <cstdio>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/pipeline/box_demo.h"
#include "graspkit/vision/image_view.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/model_lookup.h"
#endif

namespace graspkit::cli {

void RegisterPose(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("pose", "Map an image grasp to the gripper pose in the robot base frame (eqs 2-6)");
  struct Opts {
    std::string grasp, depth, camera, hand_eye;
    double depth_scale = 0.0;  // 0: not given
    int window = 3;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--grasp", o->grasp,
                  "\"x y w h theta_deg\": centre, opening, jaw (pixels, w and h > 0), angle (deg)")
      ->required();
  cmd->add_option("--depth", o->depth,
                  "Depth image: float32 TIFF in metres, or 16-bit PNG (with --depth-scale)")
      ->required();
  AddDepthScaleOption(cmd, o->depth_scale);
  cmd->add_option("--camera", o->camera, "Intrinsics JSON {fx, fy, cx, cy, width, height[, distortion]}")
      ->required();
  cmd->add_option("--hand-eye", o->hand_eye, "Hand-eye JSON: X_BC as a 4x4 (camera in base)")->required();
  cmd->add_option("--window", o->window, "Half-size of the median depth window, pixels (default 3)")
      ->check(IntRange(0, 50));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const std::vector<double> v = ParseNumbers(o->grasp, "--grasp", 5, "\"x y w h theta_deg\"");
    const Grasp g{v[0], v[1], v[2], v[3], WrapHalfPi(DegToRad(v[4]))};
    if (!(g.w > 0 && g.h > 0)) throw UsageError("--grasp: w and h must be > 0, got \"" + o->grasp + "\"");
    const CameraIntrinsics K = IntrinsicsFromJson(ReadJsonFile(o->camera));
    const Eigen::Isometry3d X_BC = HandEyeFromJson(ReadJsonFile(o->hand_eye));
    const cv::Mat depth = ReadCameraDepth(o->depth, K, o->depth_scale);
    if (g.x < 0 || g.x > K.width - 1 || g.y < 0 || g.y > K.height - 1) {
      throw UsageError("--grasp centre (" + std::to_string(g.x) + ", " + std::to_string(g.y) +
                       ") lies outside the " + std::to_string(K.width) + "x" + std::to_string(K.height) +
                       " image");
    }
    DepthWindowParams window;
    window.half_window_px = o->window;
    const GripperPose pose = GraspToBase(g, ViewOfDepth(depth), K, X_BC, window);
    if (!o->json) {
      std::fputs(FormatGripperPose(g, pose).c_str(), stdout);
      return;
    }
    nlohmann::json j = GripperPoseToJson(pose);
    j["grasp"] = GraspToJson(g);
    PrintJson(j);
  });
}

// `graspkit demo --box` (registered in cmd_demo.cpp): a box on a table seen by an overhead RGB-D
// camera, the detector's (or the reference) grasp mapped to the base frame, and the joints.
void RunBoxDemoCommand(const BoxDemoOpts& o) {
  if (!o.out_dir.empty()) PrepareOutputFolder("-o", o.out_dir);
#ifndef GRASPKIT_HAS_NETS
  if (!o.model.empty()) throw UsageError("--model: this graspkit was built without the detector");
#endif
  BoxDemoParams params;
  params.robot = o.robot;
  params.tool_m = o.tool_m;
  params.reference = o.reference;
#ifdef GRASPKIT_HAS_NETS
  if (!o.reference) params.model = nets::ResolveModelPath(o.model);
#endif
  const BoxDemoResult demo = RunBoxDemo(params);
  if (!o.out_dir.empty()) WriteBoxDemoFolder(demo, o.out_dir);
  if (o.json) return PrintJson(BoxDemoToJson(demo));
  std::fputs(FormatBoxDemoReport(demo).c_str(), stdout);
  if (!o.out_dir.empty())
    std::printf("wrote r.png d.tiff grasp.png camera.json X_BC.json to %s\n", o.out_dir.c_str());
}

}  // namespace graspkit::cli
