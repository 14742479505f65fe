#pragma once
/// @file
/// Writes simulated calibration views (graspkit/sim/calibration_views.h) as the folder that
/// `graspkit calibrate intrinsics` and `graspkit calibrate hand-eye` read, with the truth beside
/// it. Part of graspkit::calibration_study.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/sim/calibration_views.h"

namespace graspkit::sim {

/// Writes into `dir` (created if missing):
/// - view_000.png, view_001.png, …: the colour renders;
/// - poses.json: per view the flange pose X_BF (position_m, rotation_vector_rad, as a UR
///   controller reports it) and the joints, and "robot" (graspkit/calibration/robot_poses.h);
/// - board.json: {"cols", "rows", "square_m"} (inner corners);
/// - truth/camera.json, truth/X_BC.json (the camera in the base) and truth/X_FM.json (the board
///   in the flange), which calibration must give back.
/// Each file is written atomically.
/// @returns the paths written.
/// @throws DataError naming a file that cannot be written.
std::vector<std::filesystem::path> WriteCalibrationViewFolder(const std::filesystem::path& dir,
                                                              const CalibrationViewSet& set);

/// `graspkit sim calibration-views --json`: {"views", "draws", "robot", "board", "camera", "X_BC",
/// "written"}.
nlohmann::json CalibrationViewSetJson(const CalibrationViewSet& set, const std::vector<std::filesystem::path>& written);

/// What `graspkit sim calibration-views` prints: the views, the board, what was written to `dir`.
std::string FormatCalibrationViewSet(const CalibrationViewSet& set, const std::filesystem::path& dir);

}  // namespace graspkit::sim
