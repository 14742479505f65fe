#include "graspkit/core/grasp_pose.h"

#include <cmath>

#include "graspkit/core/error.h"
#include "graspkit/core/rotation.h"

namespace graspkit {

GripperPose GraspToBaseAtDepth(const Grasp& grasp, double z_m, const CameraIntrinsics& K,
                               const Eigen::Isometry3d& X_BC) {
  GRASPKIT_CHECK_ARG(grasp.IsFinite(), "grasp is not finite: ", ToString(grasp));
  GRASPKIT_CHECK_ARG(grasp.w >= 0 && grasp.h >= 0, "grasp width and height must be >= 0, got w=",
                     grasp.w, " h=", grasp.h);
  K.Validate();
  GRASPKIT_CHECK_ARG(IsRotation(X_BC.linear(), 1e-6) && X_BC.translation().allFinite(),
                     "hand-eye X_BC is not a rigid transform (rotation not orthonormal or not finite)");
  GripperPose pose;
  pose.depth_m = z_m;
  const Eigen::Vector3d p_CG = Deproject(K, grasp.x, grasp.y, z_m);
  pose.X_CG.linear() = Eigen::AngleAxisd(-grasp.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.X_CG.translation() = p_CG;
  pose.X_BG = X_BC * pose.X_CG;
  // Metric sizes from the deprojected edges, so that fx ≠ fy is right at every θ.
  const Eigen::Vector2d d = grasp.OpeningDirection();
  const Eigen::Vector2d j(-d.y(), d.x());
  if (K.distortion.empty()) {
    pose.opening_m = z_m * std::hypot(grasp.w * d.x() / K.fx, grasp.w * d.y() / K.fy);
    pose.jaw_m = z_m * std::hypot(grasp.h * j.x() / K.fx, grasp.h * j.y() / K.fy);
  } else {
    // The lens magnifies unevenly: deproject the edge midpoints themselves at the centre's Z.
    const Eigen::Vector2d c(grasp.x, grasp.y);
    auto span_m = [&](const Eigen::Vector2d& half) {
      const Eigen::Vector2d a = c + half, b = c - half;
      return (Deproject(K, a.x(), a.y(), z_m) - Deproject(K, b.x(), b.y(), z_m)).norm();
    };
    pose.opening_m = span_m(0.5 * grasp.w * d);
    pose.jaw_m = span_m(0.5 * grasp.h * j);
  }
  return pose;
}

GripperPose GraspToBase(const Grasp& grasp, const DepthImageView& depth, const CameraIntrinsics& K,
                        const Eigen::Isometry3d& X_BC, const DepthWindowParams& window) {
  K.Validate();
  GRASPKIT_CHECK_DATA(depth.width == K.width && depth.height == K.height, "depth image is ",
                     depth.width, "x", depth.height, " but the camera intrinsics say ", K.width, "x",
                     K.height);
  GRASPKIT_CHECK_ARG(grasp.IsFinite(), "grasp is not finite: ", ToString(grasp));
  // The depth image is registered to the raw (distorted) image, so Z is read at the raw pixel;
  // Deproject undoes the lens distortion.
  const DepthReading z = RobustDepthAt(depth, grasp.x, grasp.y, window);
  GRASPKIT_CHECK_DATA(z.depth_m.has_value(), "no valid depth within ", window.half_window_px,
                     " px of the grasp centre (", grasp.x, ", ", grasp.y, "): all ", z.window_pixels,
                     " pixels are NaN, zero or out of range");
  GripperPose pose = GraspToBaseAtDepth(grasp, *z.depth_m, K, X_BC);
  pose.depth_valid_pixels = z.valid_pixels;
  return pose;
}

}  // namespace graspkit
