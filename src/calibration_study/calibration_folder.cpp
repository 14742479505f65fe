#include "graspkit/calibration_study/calibration_folder.h"

#include <nlohmann/json.hpp>

#include "graspkit/calibration/board.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/file_io.h"
#include "graspkit/sim_bridge/frame_image.h"
#include "graspkit/vision/image_io.h"
#include "calibration_internal.h"

namespace graspkit::sim {

std::vector<std::filesystem::path> WriteCalibrationViewFolder(const std::filesystem::path& dir,
                                                              const CalibrationViewSet& set) {
  std::filesystem::create_directories(dir / "truth");
  std::vector<std::filesystem::path> written;
  const std::vector<calibration::RobotPoseView> poses = internal::RobotPosesOf(set);
  for (size_t i = 0; i < set.views.size(); ++i) {
    WriteImageAtomic(dir / poses[i].image, BgrImageOf(set.views[i].frame));
    written.push_back(dir / poses[i].image);
  }
  const auto write = [&](const std::filesystem::path& path, const nlohmann::json& j) {
    WriteFileAtomic(path, j.dump(2) + "\n");
    written.push_back(path);
  };
  write(dir / "poses.json", calibration::RobotPosesToJson(poses, set.robot));
  write(dir / "board.json", calibration::ChessboardToJson(internal::BoardSpecOf(set.board)));
  write(dir / "truth" / "camera.json", IntrinsicsToJson(set.camera));
  write(dir / "truth" / "X_BC.json", HandEyeToJson(set.X_BC));
  write(dir / "truth" / "X_FM.json", {{"X_FM", TransformToJson(set.X_FM)}});
  return written;
}

}  // namespace graspkit::sim
