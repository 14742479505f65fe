#pragma once
/// @file
/// The board's pose in the camera from its detected corners (cv::solvePnP), the per-view input
/// of hand-eye calibration.

#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "graspkit/calibration/board.h"
#include "graspkit/core/camera.h"

namespace graspkit::calibration {

struct BoardPose {
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();  ///< Board M in camera C.
  double rms_px = 0;  ///< RMS distance between the detected and the reprojected corners, pixels.
};

/// X_CM from the corners in canonical order (FindChessboard): cv::solvePnP (SOLVEPNP_ITERATIVE)
/// with K's distortion.
/// @throws std::invalid_argument when K or the board is not valid or `corners` does not hold
///   board.corner_count() finite points; DataError when solvePnP fails.
BoardPose BoardPoseInCamera(const std::vector<cv::Point2f>& corners, const ChessboardSpec& board,
                            const CameraIntrinsics& K);

/// K as OpenCV's 3×3 camera matrix (CV_64F) and its distortion as a 1×N row (empty: 1×0).
cv::Mat CameraMatrixOf(const CameraIntrinsics& K);
cv::Mat DistortionOf(const CameraIntrinsics& K);

}  // namespace graspkit::calibration
