#pragma once
// Internal to graspkit::calibration_study: the simulated board as a calibration::ChessboardSpec, and
// the simulated views as the flange poses of poses.json, named as the folder names their images
// (CalibrationViewImage).
#include <vector>

#include "graspkit/calibration/board.h"
#include "graspkit/calibration/robot_poses.h"
#include "graspkit/sim/calibration_views.h"

namespace graspkit::sim::internal {

inline calibration::ChessboardSpec BoardSpecOf(const HeldChessboard& b) { return {b.cols, b.rows, b.square_m}; }

inline std::vector<calibration::RobotPoseView> RobotPosesOf(const CalibrationViewSet& set) {
  std::vector<calibration::RobotPoseView> poses;
  for (size_t i = 0; i < set.views.size(); ++i) {
    poses.push_back({CalibrationViewImage(static_cast<int>(i)), set.views[i].X_BF, set.views[i].q});
  }
  return poses;
}

}  // namespace graspkit::sim::internal
