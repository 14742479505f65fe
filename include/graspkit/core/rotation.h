#pragma once
/// @file
/// Rotation helpers. Roll-pitch-yaw is the fixed-axis X-Y-Z convention:
/// R = Rz(yaw) · Ry(pitch) · Rx(roll) (as URDF and ROS use).

#include <Eigen/Geometry>

namespace graspkit {

/// R = Rz(yaw) · Ry(pitch) · Rx(roll), radians.
Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw);

/// (roll, pitch, yaw) of R, radians; pitch in [−π/2, π/2]. At pitch = ±π/2 roll is set to 0.
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R);

/// The angle of the rotation R_a⁻¹ R_b, radians, in [0, π].
double RotationDistance(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b);

/// True when R is orthonormal with determinant +1 within `tol`.
bool IsRotation(const Eigen::Matrix3d& R, double tol = 1e-6);

}  // namespace graspkit
