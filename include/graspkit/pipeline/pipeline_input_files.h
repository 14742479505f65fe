#pragma once
/// @file
/// The pipeline's input read from files, as `graspkit detect` and `graspkit demo --rgb` take them:
/// the colour image, and optionally the depth with its intrinsics and hand-eye, the arm, and an
/// image of the empty scene. Every file is read and checked here, before any model is loaded.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/data/cornell.h"
#include "graspkit/pipeline/grasp_pipeline.h"

namespace graspkit {

/// The files (and the arm) of one pipeline run. Empty paths are not given.
struct PipelineInputFiles {
  std::filesystem::path rgb;  ///< Colour image (any format OpenCV reads). @pre not empty.
  /// Depth image, the size of `rgb`: float32 TIFF in metres, or 16-bit PNG with `depth_scale`.
  /// Needs `camera` and `hand_eye`.
  std::filesystem::path depth;
  double depth_scale = 0.0;        ///< Metres per stored depth unit (0: not given; float TIFF is metres).
  /// How messages name the scale (DepthReadOptions::scale_name): a command line passes its flag.
  std::string depth_scale_name = DepthReadOptions{}.scale_name;
  std::filesystem::path camera;    ///< Intrinsics JSON (config/json_config.h IntrinsicsFromJson).
  std::filesystem::path hand_eye;  ///< Hand-eye JSON: X_BC, the camera in the robot base.
  std::string robot;               ///< "ur5" or "ur5e"; empty: no joints are planned. Needs `depth`.
  double tool_m = 0.15;            ///< Flange to gripper centre along the flange's z axis, metres.
  std::optional<JointVector> q_current;  ///< The arm's joints now (default: home), radians.
  std::filesystem::path background;      ///< Image of the empty scene, the size of `rgb`.
};

/// Reads and checks every file of `files` (CheckPipelineInput), so that a bad one fails before any
/// model is loaded. A depth image that mostly holds no reading is read, with a line about it added
/// to `warnings` when given.
/// @throws DataError naming the file that is missing, unreadable or does not fit the others;
///   std::invalid_argument for a depth without camera and hand-eye (or the reverse), a robot
///   without depth, or an unknown robot name.
PipelineInput ReadPipelineInput(const PipelineInputFiles& files, std::vector<std::string>* warnings = nullptr);

/// A depth image at the camera's size, read as ReadPipelineInput reads it: float32 TIFF in metres,
/// or 16-bit PNG times `read.scale` (0 = not given; errors name `read.scale_name`), its depths
/// checked. A depth image that is mostly without readings adds a line to `warnings` (when not null).
/// @throws graspkit::DataError for a missing, corrupt, wrongly sized or implausible image.
cv::Mat ReadCameraDepth(const std::filesystem::path& path, const CameraIntrinsics& camera,
                        const DepthReadOptions& read, std::vector<std::string>* warnings = nullptr);

}  // namespace graspkit
