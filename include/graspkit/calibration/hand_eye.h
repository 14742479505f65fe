#pragma once
/// @file
/// Hand-eye calibration: where the camera is relative to the robot, from views of a chessboard
/// (cv::calibrateHandEye, which solves AX = XB by one of five published methods).
///
/// Frames: B robot base, F flange (as the controller reports it), C camera, M board (board.h).
/// - Eye-to-hand (the paper's set-up: the camera is fixed above the table, the board held by the
///   flange): unknown X_BC (camera in base) and the constant X_FM (board in flange). Each view i
///   satisfies X_BF_i · X_FM = X_BC · X_CM_i.
/// - Eye-in-hand (the camera on the flange, the board fixed on the table): unknown X_FC (camera in
///   flange) and the constant X_BM (board in base): X_BF_i · X_FC · X_CM_i = X_BM.

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace graspkit::calibration {

enum class HandEyeSetup { kEyeToHand, kEyeInHand };

/// Tsai-Lenz 1989, Park-Martin 1994, Horaud-Dornaika 1995, Andreff et al. 1999, Daniilidis 1999
/// (OpenCV's CALIB_HAND_EYE_*).
enum class HandEyeMethod { kTsai, kPark, kHoraud, kAndreff, kDaniilidis };

/// "eye-to-hand" | "eye-in-hand". @throws std::invalid_argument naming the value and the valid names.
HandEyeSetup ParseHandEyeSetup(const std::string& name);
std::string HandEyeSetupName(HandEyeSetup setup);
/// "tsai" | "park" | "horaud" | "andreff" | "daniilidis".
/// @throws std::invalid_argument naming the value and the valid names.
HandEyeMethod ParseHandEyeMethod(const std::string& name);
std::string HandEyeMethodName(HandEyeMethod method);
/// The five methods, in the enum's order.
const std::vector<HandEyeMethod>& AllHandEyeMethods();

/// The difference between two poses of one frame.
struct PoseDifference {
  double translation_mm = 0;  ///< Distance between the origins, millimetres.
  double rotation_deg = 0;    ///< Angle of the relative rotation, degrees, in [0, 180].
};
PoseDifference DifferenceBetween(const Eigen::Isometry3d& X_a, const Eigen::Isometry3d& X_b);

/// Median and maximum of a set of PoseDifference.
struct ResidualSummary {
  double median_translation_mm = 0, max_translation_mm = 0;
  double median_rotation_deg = 0, max_rotation_deg = 0;
};
ResidualSummary SummarizeResiduals(const std::vector<PoseDifference>& residuals);

struct HandEyeCalibration {
  HandEyeSetup setup = HandEyeSetup::kEyeToHand;
  HandEyeMethod method = HandEyeMethod::kPark;
  /// Eye-to-hand: X_BC, the camera in the base. Eye-in-hand: X_FC, the camera in the flange.
  Eigen::Isometry3d X_camera = Eigen::Isometry3d::Identity();
  /// Eye-to-hand: X_FM, the board in the flange. Eye-in-hand: X_BM, the board in the base. The
  /// mean over the views (rotation: the nearest rotation to the mean matrix).
  Eigen::Isometry3d X_board = Eigen::Isometry3d::Identity();
  /// Per view, the board pose in B through the robot chain against the one the camera saw:
  /// eye-to-hand X_BF_i · X_FM vs X_BC · X_CM_i; eye-in-hand X_BM vs X_BF_i · X_FC · X_CM_i.
  std::vector<PoseDifference> residuals;
  ResidualSummary summary;
};

/// Solves for the camera and the board.
/// @param X_BF the flange in the base at each view (robot_poses.h).
/// @param X_CM the board in the camera at each view (BoardPoseInCamera), same order.
/// @throws std::invalid_argument when the sizes differ or a pose is not a finite rigid
///   transform; DataError when fewer than 3 views are given, or the flange's rotations between
///   views are too small (all under 2°) or all about parallel axes (within 5°: hand-eye is then
///   not determined), naming what was measured.
HandEyeCalibration CalibrateHandEye(const std::vector<Eigen::Isometry3d>& X_BF,
                                    const std::vector<Eigen::Isometry3d>& X_CM, HandEyeSetup setup,
                                    HandEyeMethod method);

/// One method's outcome in a comparison.
struct HandEyeMethodResult {
  HandEyeMethod method = HandEyeMethod::kPark;
  bool ok = false;
  std::string error;           ///< Why the method failed (when !ok).
  HandEyeCalibration result;   ///< When ok.
  PoseDifference from_chosen;  ///< X_camera against the chosen method's (when ok).
};

struct HandEyeComparison {
  HandEyeCalibration chosen;                 ///< The chosen method's calibration.
  std::vector<HandEyeMethodResult> methods;  ///< Every method, in AllHandEyeMethods() order.
  PoseDifference spread;                     ///< The largest from_chosen over the methods that succeeded.
};

/// Runs all five methods: `chosen` as CalibrateHandEye (its errors pass on); a failure of another
/// method is recorded, not thrown.
HandEyeComparison CompareHandEyeMethods(const std::vector<Eigen::Isometry3d>& X_BF,
                                        const std::vector<Eigen::Isometry3d>& X_CM, HandEyeSetup setup,
                                        HandEyeMethod chosen);

}  // namespace graspkit::calibration
