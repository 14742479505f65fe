#pragma once
/// @file
/// From a grasp in the image to the gripper pose in the robot base frame (SPEC §2, eqs 2-6).
///
/// Frames: B robot base, C camera (x right, y down, z along the optical axis), G gripper
/// (x = opening/closing direction, z = approach, y = z × x; origin at the grasp centre point).

#include <string>

#include <Eigen/Geometry>

#include "graspkit/core/camera.h"
#include "graspkit/core/grasp.h"

namespace graspkit {

/// The gripper pose that realises an image grasp.
struct GripperPose {
  Eigen::Isometry3d X_BG = Eigen::Isometry3d::Identity();  ///< Gripper frame G in base B.
  Eigen::Isometry3d X_CG = Eigen::Isometry3d::Identity();  ///< Gripper frame G in camera C.
  /// Jaw opening, metres: the distance between the deprojected midpoints of the two jaw edges at
  /// Z (w·Z/fx when fx = fy and there is no distortion).
  double opening_m = 0.0;
  double jaw_m = 0.0;       ///< Jaw (plate) extent, metres, likewise from h.
  double depth_m = 0.0;     ///< Z used for the deprojection, metres.
  int depth_valid_pixels = 0;  ///< How many valid pixels the robust depth used.
};

/// Maps `grasp` to the base frame: p_CG = deproject(x, y, Z) with Z the robust depth at the
/// centre (eqs 3-4), p_BG = X_BC · p_CG (eqs 5-6); G's approach axis is the optical axis +z_C,
/// and its opening axis is the image opening direction (cos θ, −sin θ) in C — that is,
/// R_CG = Rz(−θ): θ is counter-clockwise as seen on screen, i.e. about −z_C.
/// @throws std::invalid_argument when the grasp is not finite, w or h is not > 0, the
///   intrinsics are invalid or X_BC is not a rigid transform.
/// @throws DataError when the depth image size differs from the intrinsics, no valid depth lies
///   around the centre, or the camera's distortion cannot be undone at the grasp (the message
///   says which).
GripperPose GraspToBase(const Grasp& grasp, const DepthImageView& depth, const CameraIntrinsics& K,
                        const Eigen::Isometry3d& X_BC, const DepthWindowParams& window = {});

/// The same mapping with a known depth Z at the grasp centre.
/// @throws std::invalid_argument as GraspToBase, or when z_m is not finite and > 0.
GripperPose GraspToBaseAtDepth(const Grasp& grasp, double z_m, const CameraIntrinsics& K,
                               const Eigen::Isometry3d& X_BC);

/// The pose as `graspkit pose` prints it: the grasp (px, deg), the depth used, p_BG (m), roll,
/// pitch, yaw about the base axes (deg), the opening and jaw (m); one line each.
std::string FormatGripperPose(const Grasp& grasp, const GripperPose& pose);

}  // namespace graspkit
