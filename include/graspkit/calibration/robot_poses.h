#pragma once
/// @file
/// poses.json: the flange pose X_BF at each calibration view, as a robot controller reports it.
///
/// @code
///   {"robot": "ur5",                                    // optional: "ur5" | "ur5e"
///    "views": [
///      {"image": "view_000.png",
///       "position_m": [x, y, z], "rotation_vector_rad": [rx, ry, rz],   // UR's p[x, y, z, rx, ry, rz]
///       "joints_rad": [q1, q2, q3, q4, q5, q6]}]}                     // optional
/// @endcode
///
/// A view gives a pose, joints, or both. A pose is `position_m` with exactly one rotation:
/// `rotation_vector_rad` (axis · angle), `quaternion_wxyz` or `quaternion_xyzw` (ROS order; norm
/// within 1e-3 of 1, normalised). Joints are turned into the flange pose by the forward kinematics
/// of "robot" (no tool offset: the flange F); when a view gives both they must agree within 1 mm
/// and 0.1°, which catches a controller that reports the tool centre point instead of the flange.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit::calibration {

struct RobotPoseView {
  std::string image;  ///< The view's image file, relative to the images' folder.
  Eigen::Isometry3d X_BF = Eigen::Isometry3d::Identity();  ///< Flange F in base B.
  std::optional<JointVector> joints;  ///< The joint angles, radians, when the file gives them.
};

/// Parses poses.json strictly: unknown and missing keys, arrays of the wrong size, no or two
/// rotations, a quaternion off unit norm, joints without a robot, a pose that disagrees with the
/// joints' forward kinematics and a repeated image name are errors naming the view.
/// @param robot_override replaces the file's "robot" when given ("ur5" | "ur5e").
/// @throws DataError naming the view and the problem; std::invalid_argument for an unknown
///   robot_override.
std::vector<RobotPoseView> RobotPosesFromJson(
    const nlohmann::json& j, const std::optional<std::string>& robot_override = std::nullopt);

/// The file as the simulator writes it: "robot" (when not empty), and per view "image",
/// "position_m", "rotation_vector_rad" and, when present, "joints_rad".
nlohmann::json RobotPosesToJson(const std::vector<RobotPoseView>& views, const std::string& robot = "");

/// The tolerance within which a view's pose and its joints' forward kinematics must agree.
inline constexpr double kPoseJointsToleranceM = 1e-3;
inline constexpr double kPoseJointsToleranceDeg = 0.1;

}  // namespace graspkit::calibration
