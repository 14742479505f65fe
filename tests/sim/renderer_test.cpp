#include "graspkit/sim/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include "graspkit/core/camera.h"
#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/analytic_ik.h"

namespace graspkit::sim {
namespace {

SceneParams OneBox(double x, double y, double yaw) {
  SceneParams p;
  ObjectPlacement o;
  o.model = BoxObject("box", {0.06, 0.025, 0.02}, 0.3);
  o.x_m = x;
  o.y_m = y;
  o.yaw_rad = yaw;
  o.fixed = true;
  p.objects.push_back(o);
  return p;
}

// Headless EGL may be missing on a build machine: skip, saying why.
std::unique_ptr<Renderer> MakeRenderer(const Scene& scene) {
  try {
    return std::make_unique<Renderer>(scene);
  } catch (const DataError& e) {
    if (std::string(e.what()).find("EGL") != std::string::npos) return nullptr;
    throw;
  }
}

TEST(Renderer, DepthAtThePlatformIsTheCameraHeight) {
  Scene scene(OneBox(0.05, -0.03, 0.4));
  const auto renderer = MakeRenderer(scene);
  if (!renderer) GTEST_SKIP() << "no headless EGL/OpenGL here";
  const RenderedFrame f = renderer->Render(scene);
  ASSERT_EQ(f.width, 640);
  ASSERT_EQ(f.height, 480);
  // A platform pixel away from the box: depth = camera height above the platform top.
  EXPECT_NEAR(f.depth_m[150 * 640 + 200], scene.params().camera_height_m, 1e-4);
  // The box top (0.04 m high) under its projected centre.
  const Eigen::Vector3d p_B(scene.params().platform.p_BP + Eigen::Vector3d(0.05, -0.03, 0.04));
  const Eigen::Vector2d px = Project(scene.camera(), scene.X_BC().inverse() * p_B);
  const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
  EXPECT_NEAR(f.depth_m[v * 640 + u], scene.params().camera_height_m - 0.04, 1e-4);
  EXPECT_EQ(f.segmentation[v * 640 + u], 1);
  EXPECT_EQ(f.segmentation[150 * 640 + 200], 0);
  // The box's footprint: 12 × 5 cm seen from 0.66 m with f = 615 px.
  int box_pixels = 0;
  for (std::uint8_t s : f.segmentation) box_pixels += s == 1;
  const double expected = 0.12 * 0.05 * std::pow(615.0 / 0.66, 2);
  EXPECT_NEAR(box_pixels, expected, 0.03 * expected);
  // Deprojecting the box-top pixel with the rendered depth gives the box top back.
  const Eigen::Vector3d p_back = scene.X_BC() * Deproject(scene.camera(), u, v, f.depth_m[v * 640 + u]);
  EXPECT_LT((p_back - p_B).norm(), 2e-3);
}

TEST(Renderer, SeesTheRobotAndIsDeterministic) {
  Scene scene(OneBox(0.0, 0.0, 0.0));
  const auto renderer = MakeRenderer(scene);
  if (!renderer) GTEST_SKIP() << "no headless EGL/OpenGL here";
  // Put the gripper right under the camera.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  X.translation() = scene.params().platform.p_BP + Eigen::Vector3d(0, 0, 0.3);
  scene.ResetArm(*NearestAnalyticIk(scene.robot(), X, scene.start_configuration()));
  const RenderedFrame a = renderer->Render(scene);
  const RenderedFrame b = renderer->Render(scene);
  EXPECT_EQ(a.segmentation[240 * 640 + 320], 255);
  // The wrist above the tool centre point is what the camera sees first.
  EXPECT_LT(a.depth_m[240 * 640 + 320], scene.params().camera_height_m - 0.3 - 0.1);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.depth_m, b.depth_m);
}

// A library must not change the process environment: the surfaceless platform is picked
// through eglGetPlatformDisplayEXT, not by setting EGL_PLATFORM.
TEST(Renderer, LeavesTheEnvironmentAlone) {
  const char* before = std::getenv("EGL_PLATFORM");
  const std::string saved = before ? before : "";
  Scene scene(OneBox(0.0, 0.0, 0.0));
  const auto renderer = MakeRenderer(scene);
  if (!renderer) GTEST_SKIP() << "no headless EGL/OpenGL here";
  renderer->Render(scene);
  const char* after = std::getenv("EGL_PLATFORM");
  EXPECT_EQ(after == nullptr, before == nullptr);
  if (after && before) {
    EXPECT_EQ(std::string(after), saved);
  }
}

}  // namespace
}  // namespace graspkit::sim
