#include "graspkit/vision/synthetic_scene.h"

#include <cmath>
#include <limits>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"

namespace graspkit {

SyntheticScene MakeSyntheticScene(const SyntheticSceneParams& p) {
  p.camera.Validate();
  GRASPKIT_CHECK_ARG((p.box_size_m.array() > 0).all(), "box size must be > 0, got ", p.box_size_m.transpose());
  GRASPKIT_CHECK_ARG(p.p_BC.z() > p.box_size_m.z(), "camera height ", p.p_BC.z(),
                     " m must be above the box top ", p.box_size_m.z(), " m");
  SyntheticScene s;
  s.camera = p.camera;
  s.X_BC.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // looking straight down, image x along base x
  s.X_BC.translation() = p.p_BC;
  s.X_BO.linear() = Eigen::AngleAxisd(p.box_yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.X_BO.translation() = p.p_BO + Eigen::Vector3d(0, 0, p.box_size_m.z());
  const Eigen::Isometry3d X_OB = s.X_BO.inverse();
  const Eigen::Isometry3d X_CB = s.X_BC.inverse();

  const int W = p.camera.width, H = p.camera.height;
  s.depth.create(H, W, CV_32FC1);
  s.rgb.create(H, W, CV_8UC3);
  const double z_table = p.p_BC.z();
  const double z_top = p.p_BC.z() - p.box_size_m.z();
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      // The ray through (u, v) meets the box top at Z = z_top; inside the footprint it stops there.
      const Eigen::Vector3d p_OP = X_OB * (s.X_BC * Deproject(p.camera, u, v, z_top));
      const bool on_box = std::abs(p_OP.x()) <= p.box_size_m.x() / 2 && std::abs(p_OP.y()) <= p.box_size_m.y() / 2;
      s.depth.at<float>(v, u) = static_cast<float>(on_box ? z_top : z_table);
      // A light table with a faint checker, an orange box.
      const bool check = ((u / 40) + (v / 40)) % 2 == 0;
      s.rgb.at<cv::Vec3b>(v, u) = on_box ? cv::Vec3b(40, 120, 230) : (check ? cv::Vec3b(200, 200, 196) : cv::Vec3b(186, 188, 184));
    }
  }

  // The grasp: across the short side (box y axis), at the centre of the top face.
  const Eigen::Vector3d half_open = s.X_BO.linear() * Eigen::Vector3d(0, (p.box_size_m.y() + p.grasp_margin_m) / 2, 0);
  const Eigen::Vector2d a = Project(p.camera, X_CB * (s.X_BO.translation() - half_open));
  const Eigen::Vector2d b = Project(p.camera, X_CB * (s.X_BO.translation() + half_open));
  const Eigen::Vector2d c = Project(p.camera, X_CB * s.X_BO.translation());
  GRASPKIT_CHECK_ARG(c.x() >= 0 && c.x() < W && c.y() >= 0 && c.y() < H, "box centre projects to (", c.x(), ", ",
                     c.y(), "), outside the image");
  s.grasp.x = c.x();
  s.grasp.y = c.y();
  s.grasp.w = (b - a).norm();
  s.grasp.h = p.jaw_m * p.camera.fx / z_top;
  s.grasp.theta = WrapHalfPi(std::atan2(-(b - a).y(), (b - a).x()));

  const int cu = static_cast<int>(std::lround(c.x())), cv_ = static_cast<int>(std::lround(c.y()));
  for (int dv = -p.holes_at_centre; dv <= p.holes_at_centre; ++dv) {
    for (int du = -p.holes_at_centre; du <= p.holes_at_centre; ++du) {
      const int uu = cu + du, vv = cv_ + dv;
      if (uu >= 0 && uu < W && vv >= 0 && vv < H) s.depth.at<float>(vv, uu) = std::numeric_limits<float>::quiet_NaN();
    }
  }
  return s;
}

}  // namespace graspkit
