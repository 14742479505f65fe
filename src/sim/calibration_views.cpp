#include "graspkit/sim/calibration_views.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <string>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "scene_internal.h"

namespace graspkit::sim {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

// The arm's joint frames (elbow and wrists) keep this far above the platform top when they lie
// over it, and above the floor everywhere: the capsule arm has no collision geometry.
constexpr double kArmClearance_m = 0.06;
// A ray's hit counts as the board when it lands within this of the expected distance.
constexpr double kRayTolerance_m = 1e-3;

// A board pose in the camera frame drawn uniformly over the view: a point in the middle of the
// image, a distance along its ray, a tilt about a random axis in the board's plane, a roll.
Isometry3d DrawBoardInCamera(const CameraIntrinsics& K, const CalibrationViewParams& p, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double u = K.width * (0.3 + 0.4 * unit(rng));
  const double v = K.height * (0.3 + 0.4 * unit(rng));
  const double d = p.min_distance_m + (p.max_distance_m - p.min_distance_m) * unit(rng);
  const Vector3d ray = Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0).normalized();
  const double axis_angle = 2 * M_PI * unit(rng);
  // Uniform over the tilt cone's solid angle, not over the angle (which crowds the axis).
  const double cos_max = std::cos(DegToRad(p.max_tilt_deg));
  const double tilt = std::acos(1.0 - unit(rng) * (1.0 - cos_max));
  const double roll = DegToRad(p.max_roll_deg) * (2 * unit(rng) - 1);
  const Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0.0);
  Isometry3d X_CM = Isometry3d::Identity();
  X_CM.linear() = (Eigen::AngleAxisd(tilt, axis) * Eigen::AngleAxisd(roll, Vector3d::UnitZ())).toRotationMatrix();
  X_CM.translation() = d * ray - X_CM.linear() * p.board.p_MCentre();
  return X_CM;
}

// The four corners of the white plate and its inner corners, in M.
std::vector<Vector3d> BoardPoints(const HeldChessboard& b, bool inner_corners) {
  std::vector<Vector3d> pts;
  const Vector3d c = b.p_MCentre();
  const Vector2d h = b.half_size_m();
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) pts.push_back(c + Vector3d(sx * h.x(), sy * h.y(), 0));
  }
  if (inner_corners) {
    for (int j = 0; j < b.rows; ++j) {
      for (int i = 0; i < b.cols; ++i) pts.push_back(Vector3d(i * b.square_m, j * b.square_m, 0));
    }
  }
  return pts;
}

bool PlateInImage(const CameraIntrinsics& K, const Isometry3d& X_CM, const HeldChessboard& b, int margin) {
  for (const Vector3d& p_M : BoardPoints(b, false)) {
    const Vector3d p_C = X_CM * p_M;
    if (p_C.z() < 0.05) return false;
    const Vector2d px = Project(K, p_C);
    if (px.x() < margin || px.x() > K.width - 1 - margin || px.y() < margin || px.y() > K.height - 1 - margin) {
      return false;
    }
  }
  return true;
}

bool ArmClearOfCell(const RobotModel& arm, const JointVector& q, const PlatformParams& platform) {
  const auto frames = LinkFrames(arm, q);
  const Vector3d& P = platform.p_BP;
  for (int i = 2; i <= 6; ++i) {
    const Vector3d& o = frames[i].translation();
    if (o.z() < kArmClearance_m) return false;
    const bool over = std::abs(o.x() - P.x()) < platform.half_size_m.x() + kArmClearance_m &&
                      std::abs(o.y() - P.y()) < platform.half_size_m.y() + kArmClearance_m;
    if (over && o.z() < P.z() + kArmClearance_m) return false;
  }
  return true;
}

// Every ray from the camera's centre to a board point meets the board first, at that point.
bool BoardUnoccluded(const Scene& scene, const std::set<int>& board_geoms, const Isometry3d& X_BM,
                     const HeldChessboard& b) {
  const Vector3d o = scene.X_BC().translation();
  for (const Vector3d& p_M : BoardPoints(b, true)) {
    // Aim a hair inside the plate's edge so its corners are hit, not grazed.
    const Vector3d inset = p_M + 1e-3 * (b.p_MCentre() - p_M).normalized();
    const Vector3d target = X_BM * inset;
    const Vector3d dir = target - o;
    const double length = dir.norm();
    const Vector3d unit = dir / length;
    int geom = -1;
    const mjtNum pnt[3] = {o.x(), o.y(), o.z()};
    const mjtNum vec[3] = {unit.x(), unit.y(), unit.z()};
    const mjtNum dist = mj_ray(scene.model(), scene.data(), pnt, vec, nullptr, 1, -1, &geom);
    if (geom < 0 || !board_geoms.count(geom) || std::abs(dist - length) > kRayTolerance_m) return false;
  }
  return true;
}

}  // namespace

std::string CalibrationViewImage(int i) {
  char name[32];
  std::snprintf(name, sizeof name, "view_%03d.png", i);
  return name;
}

void CalibrationViewParams::Validate() const {
  GRASPKIT_CHECK_ARG(views >= 1 && views <= 500, "calibration views must be in [1, 500], got ", views);
  board.Validate();
  GRASPKIT_CHECK_ARG(std::isfinite(min_distance_m) && min_distance_m > 0.1,
                     "minimum board distance must be > 0.1 m, got ", min_distance_m);
  GRASPKIT_CHECK_ARG(std::isfinite(max_distance_m) && max_distance_m > min_distance_m,
                     "maximum board distance must be > the minimum (", min_distance_m, " m), got ", max_distance_m);
  GRASPKIT_CHECK_ARG(std::isfinite(max_tilt_deg) && max_tilt_deg >= 0 && max_tilt_deg <= 70,
                     "board tilt must be in [0, 70] degrees, got ", max_tilt_deg);
  GRASPKIT_CHECK_ARG(std::isfinite(max_roll_deg) && max_roll_deg >= 0 && max_roll_deg <= 80,
                     "board roll must be in [0, 80] degrees, got ", max_roll_deg);
  GRASPKIT_CHECK_ARG(image_margin_px >= 0, "image margin must be >= 0 px, got ", image_margin_px);
  GRASPKIT_CHECK_ARG(max_draws_per_view >= 1, "draws per view must be >= 1, got ", max_draws_per_view);
}

CalibrationViewSet RenderCalibrationViews(const SceneParams& cell, const CalibrationViewParams& params,
                                          const CalibrationProgress& progress) {
  params.Validate();
  SceneParams with_board = cell;
  with_board.board = params.board;
  with_board.Validate();
  Scene scene(with_board);
  Renderer renderer(scene);
  std::set<int> board_geoms;
  for (int g = 0; g < scene.model()->ngeom; ++g) {
    const char* name = mj_id2name(scene.model(), mjOBJ_GEOM, g);
    if (name && std::string(name).rfind("board_", 0) == 0 && std::string(name) != "board_post") {
      board_geoms.insert(g);
    }
  }
  const RobotModel arm = with_board.robot.WithTool(Isometry3d::Identity());

  CalibrationViewSet out;
  out.camera = scene.camera();
  out.X_BC = scene.X_BC();
  out.X_FM = params.board.X_FM();
  out.board = params.board;
  out.robot = arm.name();
  const Isometry3d X_MF = out.X_FM.inverse();
  std::mt19937_64 rng(params.seed);
  while (static_cast<int>(out.views.size()) < params.views) {
    bool found = false;
    for (int draw = 0; draw < params.max_draws_per_view && !found; ++draw) {
      ++out.draws;
      const Isometry3d X_CM = DrawBoardInCamera(out.camera, params, rng);
      if (!PlateInImage(out.camera, X_CM, params.board, params.image_margin_px)) continue;
      const Isometry3d X_BM = out.X_BC * X_CM;
      const Isometry3d X_BF = X_BM * X_MF;
      std::vector<JointVector> branches = AnalyticIk(arm, X_BF);
      std::shuffle(branches.begin(), branches.end(), rng);
      for (const JointVector& q : branches) {
        if (!ArmClearOfCell(arm, q, with_board.platform)) continue;
        scene.ResetArm(q);
        if (!BoardUnoccluded(scene, board_geoms, X_BM, params.board)) continue;
        CalibrationView view;
        view.q = q;
        view.X_BF = ForwardKinematics(arm, q);
        view.X_CM = X_CM;
        view.frame = renderer.Render(scene);
        out.views.push_back(std::move(view));
        found = true;
        break;
      }
    }
    GRASPKIT_CHECK_DATA(found, "no usable calibration view ", out.views.size() + 1, " in ",
                        params.max_draws_per_view, " board poses: the ", arm.name(),
                        " cannot hold the board in the camera's view (distance ", params.min_distance_m, "-",
                        params.max_distance_m, " m)");
    if (progress) progress(static_cast<int>(out.views.size()), params.views);
  }
  return out;
}

}  // namespace graspkit::sim
