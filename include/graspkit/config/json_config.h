#pragma once
/// @file
/// Strict JSON ↔ typed structs for the camera, the hand-eye calibration and grasps. Strict: a
/// missing key, a key of the wrong type and an unknown key are errors that name the key (Drake's
/// yaml_io_options habit); the rules and messages are strict_json.h's. Takes parsed JSON or
/// text, never a path (STYLE.md habit 3).

#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "graspkit/config/strict_json.h"
#include "graspkit/core/camera.h"
#include "graspkit/core/grasp.h"
#include "graspkit/core/grasp_pose.h"

namespace graspkit {

/// {"fx", "fy", "cx", "cy", "width", "height"} (pixels) and an optional "distortion": an array
/// of 4, 5 or 8 numbers in OpenCV's order (k1, k2, p1, p2[, k3[, k4, k5, k6]]) → intrinsics,
/// validated.
/// @throws DataError naming the missing, unknown or bad key (a distortion array of another
///   length says how many numbers it held).
CameraIntrinsics IntrinsicsFromJson(const nlohmann::json& j);
/// The form IntrinsicsFromJson reads; "distortion" only when K has some.
nlohmann::json IntrinsicsToJson(const CameraIntrinsics& K);

/// The hand-eye transform X_BC (camera C in base B) as a 4×4 row-major array, either bare
/// `[[...],[...],[...],[...]]` or as `{"X_BC": [[...], ...]}`. The last row must be 0 0 0 1 and
/// the rotation orthonormal (within 1e-6).
/// @throws DataError naming what is wrong.
Eigen::Isometry3d HandEyeFromJson(const nlohmann::json& j);
/// `{"X_BC": TransformToJson(X_BC)}`, the form HandEyeFromJson reads.
nlohmann::json HandEyeToJson(const Eigen::Isometry3d& X_BC);
/// Any rigid transform as the bare 4×4 row-major array (the value of "X_BC", "X_FC", "X_FM").
nlohmann::json TransformToJson(const Eigen::Isometry3d& X);

/// A grasp as {"x", "y", "w", "h", "theta_deg"} (+ optional "score"): centre and sizes in
/// pixels, θ in degrees in the convention of grasp.h.
/// @throws DataError naming the missing, unknown or non-numeric key; `what` prefixes it.
Grasp GraspFromJson(const nlohmann::json& j, const std::string& what = "grasp");
nlohmann::json GraspToJson(const Grasp& g);
/// The gripper pose as `graspkit pose --json` prints it: p_BG_m, R_BG (rows), quaternion_wxyz,
/// rpy_deg (roll, pitch, yaw about the base axes, degrees), opening_m, jaw_m, depth_m,
/// depth_valid_pixels. Written only (the pose is computed, never read back).
nlohmann::json GripperPoseToJson(const GripperPose& pose);
/// A JSON array of grasps (ranked, best first).
std::vector<Grasp> GraspListFromJson(const nlohmann::json& j, const std::string& what);

/// A prediction file (`graspkit score --pred`, `dataset to-pred`): sample name → ranked grasps.
using Predictions = std::map<std::string, std::vector<Grasp>>;
/// {"pcd0100": [grasp, ...], ...}. @throws DataError naming `what` and the sample when it is not
///   an object of grasp arrays.
Predictions PredictionsFromJson(const nlohmann::json& j, const std::string& what);
nlohmann::json PredictionsToJson(const Predictions& predictions);

/// ParseJson is the engine's (strict_json.h); named here too for the callers in graspkit.
using config::ParseJson;
using config::ReadJsonFile;

}  // namespace graspkit
