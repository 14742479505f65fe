#pragma once
/// @file
/// Camera intrinsics and lens distortion from views of a chessboard (cv::calibrateCamera, Zhang's
/// method followed by Levenberg-Marquardt on the reprojection error).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/calibration/board.h"
#include "graspkit/calibration/chessboard.h"
#include "graspkit/core/camera.h"

namespace graspkit::calibration {

/// Which distortion coefficients are estimated (OpenCV's order k1, k2, p1, p2, k3, k4, k5, k6).
enum class DistortionModel {
  kNone,      ///< No distortion: K.distortion stays empty.
  kFour,      ///< k1, k2, p1, p2 (k3 fixed at 0): 4 coefficients.
  kFive,      ///< k1, k2, p1, p2, k3: 5 coefficients (OpenCV's default).
  kRational,  ///< k1..k6 with the rational model: 8 coefficients.
};

struct IntrinsicsParams {
  DistortionModel distortion = DistortionModel::kFive;
  /// The fewest views with the board found that the calibration accepts. @pre ≥ 3.
  int min_views = 3;
};

/// One view's fit.
struct ViewReprojection {
  std::string name;
  double rms_px = 0;  ///< RMS distance between the detected and reprojected corners, pixels.
};

struct IntrinsicsCalibration {
  /// fx, fy, cx, cy, the distortion of the model asked for, width × height = the images' size.
  CameraIntrinsics K;
  double rms_px = 0;                    ///< RMS reprojection error over every corner of every view.
  std::vector<ViewReprojection> views;  ///< The views used, in input order.
  std::vector<RejectedView> rejected;   ///< The views left out, in input order, with the reason.
  bool orientation_ambiguous = false;   ///< The board is symmetric (harmless for intrinsics).
  /// Empty, or the first pixel of the image where the fitted distortion cannot be undone
  /// (CheckDistortionInvertible's message, graspkit/core/camera.h): a grasp there cannot be
  /// deprojected. Usually a corner the views did not reach, with k3 (or k4..k6) poorly determined.
  std::string not_invertible;
};

/// Calibrates from the corners already found in each view (FindChessboards' `found`).
/// @pre every view holds board.corner_count() corners; image_size not empty.
/// @throws std::invalid_argument for a bad board, params, size or corner count;
///   DataError "intrinsics calibration needs at least 3 views with the board found, got N" when
///   fewer views are given.
IntrinsicsCalibration CalibrateIntrinsics(const std::vector<BoardObservation>& views, cv::Size image_size,
                                          const ChessboardSpec& board, const IntrinsicsParams& params = {});

/// Finds the board in every image (FindChessboards: an undecodable image, one of another size
/// than the first, and one without the board are rejected with the reason), then calibrates.
/// @throws as above; the DataError also names the rejected views.
IntrinsicsCalibration CalibrateIntrinsics(const std::vector<NamedImage>& images, const ChessboardSpec& board,
                                          const IntrinsicsParams& params = {});

}  // namespace graspkit::calibration
