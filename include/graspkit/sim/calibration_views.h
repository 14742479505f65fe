#pragma once
/// @file
/// Views for hand-eye calibration with a known truth (issue 15): the simulated arm holds a
/// chessboard (SceneParams::board) in front of the fixed overhead camera at random reachable
/// joint configurations, and each view is rendered. Calibrating from the views
/// (graspkit::calibration, `graspkit calibrate`) must give back the scene's camera and X_BC.
///
/// Frames as in scene.h; M the board frame (HeldChessboard).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "graspkit/core/camera.h"
#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/sim/renderer.h"
#include "graspkit/sim/scene.h"

namespace graspkit::sim {

/// How the views are drawn.
struct CalibrationViewParams {
  int views = 15;                    ///< @pre in [1, 500].
  std::uint64_t seed = 1;            ///< The same seed gives the same views.
  HeldChessboard board;              ///< The board the gripper holds.
  double min_distance_m = 0.28;      ///< Board centre to camera, along the view ray. @pre > 0.1.
  double max_distance_m = 0.46;      ///< @pre > min_distance_m.
  double max_tilt_deg = 35.0;        ///< Board normal away from the view ray. @pre in [0, 70].
  double max_roll_deg = 40.0;        ///< Turn of the board about its normal. @pre in [0, 80].
  int image_margin_px = 12;          ///< The plate stays this far inside the image. @pre ≥ 0.
  int max_draws_per_view = 400;      ///< Board poses tried per view before giving up. @pre ≥ 1.

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// One view: the joints, the flange pose the controller would report, and the render.
struct CalibrationView {
  JointVector q = JointVector::Zero();
  Eigen::Isometry3d X_BF = Eigen::Isometry3d::Identity();  ///< Flange in base (forward kinematics).
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();  ///< The board in the camera: the truth.
  RenderedFrame frame;
};

/// The views and the truth they were made from.
struct CalibrationViewSet {
  std::vector<CalibrationView> views;
  CameraIntrinsics camera;                                  ///< The truth: the scene's intrinsics.
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();  ///< The truth: the camera in base.
  Eigen::Isometry3d X_FM = Eigen::Isometry3d::Identity();  ///< The truth: the board in the flange.
  HeldChessboard board;
  std::string robot;  ///< The arm's name ("ur5", "ur5e").
  int draws = 0;      ///< Board poses drawn in all (the rejected ones included).
};

/// The image name of view i in a calibration folder and in poses.json: "view_000.png", ….
std::string CalibrationViewImage(int i);

/// Called after each rendered view with (views done, views asked for).
using CalibrationProgress = std::function<void(int done, int total)>;

/// Draws board poses in the camera's view (a random point of the image, a distance, a tilt and a
/// roll), keeps those the arm reaches within its joint limits with the plate wholly in the image
/// and unoccluded (MuJoCo rays from the camera to the plate's corners and centre hit the board
/// first) and no part of the arm below the platform top, and renders each.
/// @param cell the work cell; its `board` is replaced by `params.board`. Primitive fidelity.
/// @throws std::invalid_argument as CalibrationViewParams::Validate or SceneParams::Validate.
/// @throws DataError when `max_draws_per_view` draws in a row give no usable view (names the
///   view and the cell), or as Scene and Renderer.
CalibrationViewSet RenderCalibrationViews(const SceneParams& cell, const CalibrationViewParams& params,
                                          const CalibrationProgress& progress = {});

}  // namespace graspkit::sim
