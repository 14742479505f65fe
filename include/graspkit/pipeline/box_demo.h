#pragma once
/// @file
/// The built-in example `graspkit demo` runs: the synthetic box scene (graspkit/vision/
/// synthetic_scene.h) through the pipeline — the detector's best grasp, or the scene's reference
/// grasp — to the base-frame pose and the joints of a UR arm, with how far the result is from
/// the scene's truth.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/pipeline/grasp_pipeline.h"
#include "graspkit/vision/synthetic_scene.h"

namespace graspkit {

struct BoxDemoParams {
  std::string robot = "ur5";     ///< "ur5" | "ur5e".
  double tool_m = 0.15;          ///< Flange → gripper centre along the flange's z, metres. @pre in [0, 0.5].
  /// The scene's reference grasp instead of the detector's (always, in a build without the
  /// detector).
  bool reference = false;
  std::filesystem::path model;   ///< The detector (empty: the default model).
};

struct BoxDemoResult {
  std::string robot;                 ///< BoxDemoParams::robot.
  SyntheticScene scene;
  PipelineParams params;             ///< What the pipeline ran with.
  ObjectGrasp object;                ///< Ok: grasp, pose and plan are set.
  std::string source;                ///< "detector" | "reference".
  // With the detector:
  std::filesystem::path model;
  std::string describe;
  std::size_t grasps = 0;            ///< How many it found.
  double detect_ms = 0;              ///< The first detection of the process (kernels built then).
  double iou_with_reference = 0, angle_to_reference_deg = 0, centre_offset_px = 0;
  // Against the truth:
  double position_error_m = 0;       ///< |p_BG − the box's top centre|.
  int ik_branches = 0;               ///< Closed-form branches at the grasp pose.
};

/// Runs the demo. @throws std::invalid_argument for an unknown robot or a bad tool offset, or a
/// model given to a build without the detector; DataError when the model is missing, it finds
/// no grasp, or the grasp is out of the arm's reach (the reason says which).
BoxDemoResult RunBoxDemo(const BoxDemoParams& params);

/// What `graspkit demo --box` prints: the pose (FormatGripperPose), the truth and the error, the
/// joints, and with the detector its grasp against the reference; or, as JSON (`--json`), the
/// pose (GripperPoseToJson) with the grasps, the detector's numbers, the truth and the joints.
std::string FormatBoxDemoReport(const BoxDemoResult& r);
nlohmann::json BoxDemoToJson(const BoxDemoResult& r);

/// Writes the demo's inputs and its drawn grasp into `dir`, atomically: r.png, d.tiff, grasp.png,
/// camera.json, X_BC.json (what `graspkit pose` reads back).
/// @throws DataError when a file cannot be written.
void WriteBoxDemoFolder(const BoxDemoResult& r, const std::filesystem::path& dir);

}  // namespace graspkit
