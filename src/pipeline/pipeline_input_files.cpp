#include "graspkit/pipeline/pipeline_input_files.h"

#include <nlohmann/json.hpp>

#include "graspkit/config/json_config.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/data/cornell.h"

namespace graspkit {

cv::Mat ReadCameraDepth(const std::filesystem::path& path, const CameraIntrinsics& camera,
                        const DepthReadOptions& read, std::vector<std::string>* warnings) {
  cv::Mat depth = ReadDepthImage(path, cv::Size(camera.width, camera.height), read);
  const std::string warning = CheckDepthPlausible(CheckDepthImage(depth), path.string(), read);
  if (!warning.empty() && warnings) warnings->push_back(warning);
  return depth;
}

PipelineInput ReadPipelineInput(const PipelineInputFiles& f, std::vector<std::string>* warnings) {
  const bool depth = !f.depth.empty();
  GRASPKIT_CHECK_ARG(depth == !f.camera.empty() && depth == !f.hand_eye.empty(),
                     "depth, camera intrinsics and hand-eye go together: give all three or none");
  GRASPKIT_CHECK_ARG(f.robot.empty() || depth, "robot ", f.robot, " needs the depth, camera and hand-eye");
  PipelineInput input;
  input.bgr = ReadRgbImage(f.rgb);
  if (depth) {
    const CameraIntrinsics K = IntrinsicsFromJson(ReadJsonFile(f.camera));
    input.camera = K;
    input.X_BC = HandEyeFromJson(ReadJsonFile(f.hand_eye));
    input.depth = ReadCameraDepth(f.depth, K, {f.depth_scale, f.depth_scale_name}, warnings);
  }
  if (!f.robot.empty()) {
    Eigen::Isometry3d X_FT = Eigen::Isometry3d::Identity();
    X_FT.translation().z() = f.tool_m;
    input.robot = RobotModel::FromName(f.robot).WithTool(X_FT);
    if (f.q_current) input.q_current = *f.q_current;
  }
  if (!f.background.empty()) input.background = ReadRgbImage(f.background);
  CheckPipelineInput(input);
  return input;
}

}  // namespace graspkit
