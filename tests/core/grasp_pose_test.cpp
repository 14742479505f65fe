#include "graspkit/core/grasp_pose.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "error_of.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"

namespace graspkit {
namespace {

const CameraIntrinsics kK{600.0, 600.0, 320.0, 240.0, 640, 480, {}};

// Camera 1 m above the base origin looking straight down: x_C = x_B, y_C = −y_B, z_C = −z_B.
Eigen::Isometry3d OverheadCamera() {
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  X_BC.translation() << 0.5, 0.0, 1.0;
  return X_BC;
}

TEST(GraspPose, HandComputedBaseFramePose) {
  // Pixel (380, 180) at Z = 0.8: p_C = (60/600·0.8, −60/600·0.8, 0.8) = (0.08, −0.08, 0.8).
  // p_B = (0.5 + 0.08, 0 + 0.08, 1 − 0.8) = (0.58, 0.08, 0.2).
  const Grasp g{380, 180, 60, 20, DegToRad(30)};
  const GripperPose pose = GraspToBaseAtDepth(g, 0.8, kK, OverheadCamera());
  EXPECT_TRUE(pose.X_BG.translation().isApprox(Eigen::Vector3d(0.58, 0.08, 0.2), 1e-12));
  // Approach (z_G) points down in the base frame.
  EXPECT_TRUE(pose.X_BG.linear().col(2).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  // Opening direction: image (cos30, −sin30) → camera (cos30, −sin30, 0) → base (cos30, sin30, 0).
  const double c = std::cos(DegToRad(30)), s = std::sin(DegToRad(30));
  EXPECT_TRUE(pose.X_BG.linear().col(0).isApprox(Eigen::Vector3d(c, s, 0), 1e-12));
  EXPECT_NEAR(pose.X_BG.linear().determinant(), 1.0, 1e-12);
  EXPECT_NEAR(pose.opening_m, 60 * 0.8 / 600.0, 1e-12);
  EXPECT_NEAR(pose.jaw_m, 20 * 0.8 / 600.0, 1e-12);
}

TEST(GraspPose, MetricSizesFollowTheAngleWhenFxDiffersFromFy) {
  const CameraIntrinsics K{500.0, 1000.0, 320.0, 240.0, 640, 480, {}};
  // Opening along image x: w·Z/fx; along image y (θ = 90°): w·Z/fy.
  EXPECT_NEAR(GraspToBaseAtDepth({320, 240, 100, 50, 0}, 1.0, K, OverheadCamera()).opening_m, 0.2, 1e-12);
  const GripperPose vertical = GraspToBaseAtDepth({320, 240, 100, 50, DegToRad(90)}, 1.0, K, OverheadCamera());
  EXPECT_NEAR(vertical.opening_m, 0.1, 1e-12);
  EXPECT_NEAR(vertical.jaw_m, 0.1, 1e-12);  // the jaw then runs along x: 50·1/500
}

TEST(GraspPose, UsesTheRobustDepth) {
  std::vector<float> d(640 * 480, 0.75f);
  d[240 * 640 + 320] = NAN;  // a hole at the centre
  const DepthImageView view{d.data(), 640, 480, 0};
  const GripperPose pose = GraspToBase({320, 240, 40, 10, 0}, view, kK, OverheadCamera());
  EXPECT_NEAR(pose.depth_m, 0.75, 1e-6);
  EXPECT_EQ(pose.depth_valid_pixels, 48);
  EXPECT_TRUE(pose.X_BG.translation().isApprox(Eigen::Vector3d(0.5, 0, 0.25), 1e-6));
}

TEST(GraspPose, LensDistortionIsUndoneAtTheRawPixel) {
  // A real camera with a barrel lens sees a point on a table 0.8 m below it at a raw pixel; the
  // depth image (registered to the raw image) holds the table's Z there.
  CameraIntrinsics K = kK;
  K.distortion = {-0.28, 0.09, 0.0012, -0.0008, -0.012};
  const Eigen::Isometry3d X_BC = OverheadCamera();
  const double z_table = 0.8;
  for (const Eigen::Vector3d& p_BP : {Eigen::Vector3d(0.72, -0.15, 0.2), Eigen::Vector3d(0.3, 0.2, 0.2),
                                      Eigen::Vector3d(0.5, 0.0, 0.2)}) {
    const Eigen::Vector3d p_CP = X_BC.inverse() * p_BP;
    ASSERT_NEAR(p_CP.z(), z_table, 1e-12);
    const Eigen::Vector2d px = Project(K, p_CP);
    ASSERT_TRUE(px.x() >= 0 && px.x() <= 639 && px.y() >= 0 && px.y() <= 479) << px.transpose();
    std::vector<float> d(640 * 480, static_cast<float>(z_table));
    const DepthImageView view{d.data(), 640, 480, 0};
    // Jaw edges 3 cm either side along x_B: the grasp the image shows.
    const Eigen::Vector2d a = Project(K, X_BC.inverse() * (p_BP - Eigen::Vector3d(0.03, 0, 0)));
    const Eigen::Vector2d b = Project(K, X_BC.inverse() * (p_BP + Eigen::Vector3d(0.03, 0, 0)));
    const Grasp g{px.x(), px.y(), (b - a).norm(), 20, std::atan2(-(b - a).y(), (b - a).x())};
    const GripperPose pose = GraspToBase(g, view, K, X_BC);
    EXPECT_LT((pose.X_BG.translation() - p_BP).norm(), 1e-6) << p_BP.transpose();
    EXPECT_NEAR(pose.opening_m, 0.06, 5e-4) << p_BP.transpose();
    // Ignoring the lens would put an off-centre grasp millimetres away.
    if ((p_BP - Eigen::Vector3d(0.5, 0, 0.2)).norm() > 0.1) {
      EXPECT_GT((GraspToBase(g, view, kK, X_BC).X_BG.translation() - p_BP).norm(), 3e-3);
    }
  }
}

TEST(GraspPose, NoDepthAndWrongSizeAreDataErrors) {
  std::vector<float> d(640 * 480, 0.0f);
  const DepthImageView view{d.data(), 640, 480, 0};
  EXPECT_THROW(GraspToBase({320, 240, 40, 10, 0}, view, kK, OverheadCamera()), DataError);
  const DepthImageView small{d.data(), 320, 240, 0};
  EXPECT_THROW(GraspToBase({20, 20, 40, 10, 0}, small, kK, OverheadCamera()), DataError);
}

TEST(GraspPose, BadArgumentsThrow) {
  EXPECT_THROW(GraspToBaseAtDepth({NAN, 0, 1, 1, 0}, 1, kK, OverheadCamera()), std::invalid_argument);
  EXPECT_THROW(GraspToBaseAtDepth({0, 0, -1, 1, 0}, 1, kK, OverheadCamera()), std::invalid_argument);
  // A grasp of no size (issue 25 item 8): no opening to send, not an opening of 0 m.
  for (const Grasp& g : {Grasp{336, 191, 0, 0, 0}, Grasp{336, 191, 0, 10, 0}, Grasp{336, 191, 30, 0, 0}}) {
    EXPECT_EQ(test::ErrorOf<std::invalid_argument>([&] { GraspToBaseAtDepth(g, 1, kK, OverheadCamera()); }),
              "grasp width and height must be > 0, got w=" + std::to_string(static_cast<int>(g.w)) +
                  " h=" + std::to_string(static_cast<int>(g.h)));
  }
  Eigen::Isometry3d bad = OverheadCamera();
  bad.linear() *= 2.0;
  EXPECT_THROW(GraspToBaseAtDepth({0, 0, 1, 1, 0}, 1, kK, bad), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit
