#pragma once
/// @file
/// A built-in RGB-D example: a camera straight above a table with one box on it, rendered
/// exactly (no noise), with the grasp a person would label across the box's short side.
/// Used by `graspkit demo` and by the tests.

#include <opencv2/core.hpp>

#include <Eigen/Geometry>

#include "graspkit/core/camera.h"
#include "graspkit/core/grasp.h"

namespace graspkit {

/// The table is the base frame's z = 0 plane; the camera looks straight down from above it.
struct SyntheticSceneParams {
  CameraIntrinsics camera{615.0, 615.0, 320.0, 240.0, 640, 480, {}};  ///< RealSense-D435-like.
  Eigen::Vector3d p_BC{0.50, 0.0, 0.80};   ///< Camera origin in the base frame, metres.
  Eigen::Vector3d p_BO{0.52, 0.06, 0.0};   ///< Box centre on the table (base frame), metres.
  double box_yaw_rad = 0.5;                ///< Box yaw about +z_B.
  Eigen::Vector3d box_size_m{0.16, 0.05, 0.04};  ///< Length, width, height. @pre all > 0.
  double grasp_margin_m = 0.02;            ///< Opening beyond the box width.
  double jaw_m = 0.02;                     ///< Jaw plate extent.
  int holes_at_centre = 2;                 ///< A (2n+1)² block of NaN depth at the grasp centre.
};

struct SyntheticScene {
  cv::Mat rgb;    ///< CV_8UC3, BGR.
  cv::Mat depth;  ///< CV_32FC1, metres, NaN in the hole.
  CameraIntrinsics camera;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  Grasp grasp;                    ///< Across the box's short side, at its centre.
  Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();  ///< Box top-centre in the base frame.
};

/// Renders the scene. @throws std::invalid_argument for non-positive sizes or a box not in view.
SyntheticScene MakeSyntheticScene(const SyntheticSceneParams& params = {});

}  // namespace graspkit
