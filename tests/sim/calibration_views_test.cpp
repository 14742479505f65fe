#include "graspkit/sim/calibration_views.h"

#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <cmath>
#include <optional>
#include <string>

#include "graspkit/core/error.h"
#include "graspkit/core/rotation.h"

namespace graspkit::sim {
namespace {

// Headless EGL may be missing on a build machine: empty, and the test skips saying why.
std::optional<CalibrationViewSet> Render(const CalibrationViewParams& p, const SceneParams& cell = {}) {
  try {
    return RenderCalibrationViews(cell, p);
  } catch (const DataError& e) {
    if (std::string(e.what()).find("EGL") != std::string::npos) return std::nullopt;
    throw;
  }
}

double Grey(const RenderedFrame& f, const Eigen::Vector2d& px) {
  const int c = static_cast<int>(std::lround(px.x())), r = static_cast<int>(std::lround(px.y()));
  const size_t i = 3 * (static_cast<size_t>(r) * f.width + c);
  return (f.rgb[i] + f.rgb[i + 1] + f.rgb[i + 2]) / 3.0;
}

TEST(CalibrationViews, TheTruthChainsUpAndTheSquaresAreWhereTheBoardFrameSays) {
  CalibrationViewParams p;
  p.views = 4;
  p.seed = 7;
  const auto set = Render(p);
  if (!set) GTEST_SKIP() << "no headless EGL on this machine";
  ASSERT_EQ(set->views.size(), 4u);
  EXPECT_GE(set->draws, 4);
  EXPECT_EQ(set->robot, "ur5");
  const HeldChessboard& b = set->board;
  for (const CalibrationView& v : set->views) {
    // The camera's view of the board is the robot chain's: X_CM = X_BC⁻¹ · X_BF · X_FM.
    const Eigen::Isometry3d X_CM = set->X_BC.inverse() * v.X_BF * set->X_FM;
    EXPECT_LT((X_CM.translation() - v.X_CM.translation()).norm(), 1e-6);
    EXPECT_LT(RotationDistance(X_CM.linear(), v.X_CM.linear()), 1e-6);
    // Square (a, c) is black when a + c is even: its centre is at ((a − ½)s, (c − ½)s) in M.
    for (int a : {0, 1, b.cols - 1, b.cols}) {
      for (int c : {0, 1, b.rows}) {
        const Eigen::Vector3d p_M((a - 0.5) * b.square_m, (c - 0.5) * b.square_m, 0);
        const double grey = Grey(v.frame, Project(set->camera, v.X_CM * p_M));
        if ((a + c) % 2 == 0) {
          EXPECT_LT(grey, 60) << "square " << a << "," << c;
        } else {
          EXPECT_GT(grey, 150) << "square " << a << "," << c;
        }
      }
    }
  }
}

TEST(CalibrationViews, TheSameSeedGivesTheSameViews) {
  CalibrationViewParams p;
  p.views = 2;
  p.seed = 3;
  const auto a = Render(p), b = Render(p);
  if (!a) GTEST_SKIP() << "no headless EGL on this machine";
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(a->views[i].q, b->views[i].q);
    EXPECT_EQ(a->views[i].frame.rgb, b->views[i].frame.rgb);
  }
  p.seed = 4;
  const auto c = Render(p);
  EXPECT_NE(a->views[0].q, c->views[0].q);
}

TEST(CalibrationViews, BadParametersNameTheField) {
  CalibrationViewParams p;
  p.views = 0;
  EXPECT_THROW(RenderCalibrationViews({}, p), std::invalid_argument);
  p = {};
  p.max_distance_m = p.min_distance_m;
  EXPECT_THROW(RenderCalibrationViews({}, p), std::invalid_argument);
  p = {};
  p.board.standoff_m = 0.05;  // inside the fingers
  try {
    RenderCalibrationViews({}, p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("standoff"), std::string::npos) << e.what();
  }
}

TEST(CalibrationViews, AnUnreachableRangeIsADataErrorNotAHang) {
  CalibrationViewParams p;
  p.views = 1;
  p.min_distance_m = 0.15;  // the board would have to rise above the arm's reach
  p.max_distance_m = 0.16;
  p.max_draws_per_view = 30;
  SceneParams cell;
  cell.camera_height_m = 1.4;  // and the camera far above: nothing fits
  try {
    RenderCalibrationViews(cell, p);
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    if (std::string(e.what()).find("EGL") != std::string::npos) GTEST_SKIP() << "no headless EGL";
    EXPECT_NE(std::string(e.what()).find("no usable calibration view 1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspkit::sim
