#include "graspkit/core/grasp_pose.h"

#include <cmath>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rotation.h"
#include "graspkit/core/text.h"

namespace graspkit {

GripperPose GraspToBaseAtDepth(const Grasp& grasp, double z_m, const CameraIntrinsics& K,
                               const Eigen::Isometry3d& X_BC) {
  GRASPKIT_CHECK_ARG(grasp.IsFinite(), "grasp is not finite: ", ToString(grasp));
  // A grasp of no size has no opening to send the gripper: refused rather than an opening of 0 m.
  GRASPKIT_CHECK_ARG(grasp.w > 0 && grasp.h > 0, "grasp width and height must be > 0, got w=", grasp.w,
                     " h=", grasp.h);
  K.Validate();
  GRASPKIT_CHECK_ARG(IsRotation(X_BC.linear(), 1e-6) && X_BC.translation().allFinite(),
                     "hand-eye X_BC is not a rigid transform (rotation not orthonormal or not finite)");
  GRASPKIT_CHECK_ARG(std::isfinite(z_m) && z_m > 0, "depth must be finite and > 0, got ", z_m);
  GripperPose pose;
  pose.depth_m = z_m;
  // The arguments are checked: what Deproject can still refuse is a pixel where the camera's
  // distortion does not invert, a fact about the camera file.
  const auto deproject = [&](double u, double v) {
    try {
      return Deproject(K, u, v, z_m);
    } catch (const std::invalid_argument& e) {
      throw DataError(e.what());
    }
  };
  const Eigen::Vector3d p_CG = deproject(grasp.x, grasp.y);
  pose.X_CG.linear() = Eigen::AngleAxisd(-grasp.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.X_CG.translation() = p_CG;
  pose.X_BG = X_BC * pose.X_CG;
  // Metric sizes: the edge midpoints deprojected at the centre's Z, so that fx ≠ fy is right at
  // every θ and a lens that magnifies unevenly is undone too.
  const Eigen::Vector2d d = grasp.OpeningDirection();
  const Eigen::Vector2d j(-d.y(), d.x());
  const Eigen::Vector2d c(grasp.x, grasp.y);
  auto span_m = [&](const Eigen::Vector2d& half) {
    const Eigen::Vector2d a = c + half, b = c - half;
    return (deproject(a.x(), a.y()) - deproject(b.x(), b.y())).norm();
  };
  pose.opening_m = span_m(0.5 * grasp.w * d);
  pose.jaw_m = span_m(0.5 * grasp.h * j);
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

std::string FormatGripperPose(const Grasp& g, const GripperPose& pose) {
  const Eigen::Vector3d& p = pose.X_BG.translation();
  const Eigen::Vector3d rpy = RpyFromRotation(pose.X_BG.linear());
  std::string out;
  Appendf(&out, "grasp (px, deg)      x %.1f  y %.1f  w %.1f  h %.1f  theta %.1f\n", g.x, g.y, g.w, g.h,
          RadToDeg(g.theta));
  Appendf(&out, "depth at centre      %.4f m (median of %d valid pixels)\n", pose.depth_m, pose.depth_valid_pixels);
  Appendf(&out, "p_BG (m)             %.4f %.4f %.4f\n", p.x(), p.y(), p.z());
  Appendf(&out, "rpy_BG (deg)         %.2f %.2f %.2f\n", RadToDeg(rpy.x()), RadToDeg(rpy.y()), RadToDeg(rpy.z()));
  Appendf(&out, "opening / jaw (m)    %.4f / %.4f\n", pose.opening_m, pose.jaw_m);
  return out;
}

}  // namespace graspkit
