#pragma once
/// @file
/// Hand-eye calibration from what a user has: the board found in each image (chessboard.h), the
/// flange pose of each image (robot_poses.h) and the camera (intrinsics_calibration.h). Each
/// view's board pose by PnP (board_pose.h), then all five methods (hand_eye.h).

#include <string>
#include <vector>

#include "graspkit/calibration/chessboard.h"
#include "graspkit/calibration/hand_eye.h"
#include "graspkit/calibration/robot_poses.h"
#include "graspkit/core/camera.h"

namespace graspkit::calibration {

/// How well the board pose of one used view fits its corners.
struct BoardViewFit {
  std::string image;
  double pnp_rms_px = 0;  ///< RMS distance between the detected and the reprojected corners.
};

struct BoardViewsHandEye {
  HandEyeComparison comparison;        ///< Residuals in the order of `views`.
  std::vector<BoardViewFit> views;     ///< The views used, in the order of `seen.found`.
  std::vector<RejectedView> rejected;  ///< `seen.rejected`, then views without a pose or whose PnP failed.
};

/// Pairs each view of `seen.found` with the pose of the same image name in `poses`, finds the
/// board in the camera by PnP with K, and compares the five methods (`method` chosen).
/// @throws DataError as RequireViews ("hand-eye calibration needs at least 3 views ...") when
///   fewer than 3 views remain, or as CompareHandEyeMethods; std::invalid_argument when K or the
///   board is not valid.
BoardViewsHandEye CalibrateHandEyeFromViews(const BoardObservations& seen, const std::vector<RobotPoseView>& poses,
                                            const ChessboardSpec& board, const CameraIntrinsics& K,
                                            HandEyeSetup setup, HandEyeMethod method);

}  // namespace graspkit::calibration
