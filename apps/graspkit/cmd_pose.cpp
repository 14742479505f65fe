// graspkit pose: an image grasp → the gripper pose in the robot base frame.
#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/vision/image_view.h"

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
    nlohmann::json j = GripperPoseToJson(pose);
    j["grasp"] = GraspToJson(g);
    PrintReport(o->json, j, FormatGripperPose(g, pose));
  });
}

}  // namespace graspkit::cli
