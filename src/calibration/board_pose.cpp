#include "graspkit/calibration/board_pose.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "graspkit/core/error.h"
#include "cv_helpers.h"

namespace graspkit::calibration {

cv::Mat CameraMatrixOf(const CameraIntrinsics& K) {
  return (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
}

cv::Mat DistortionOf(const CameraIntrinsics& K) {
  cv::Mat d(1, static_cast<int>(K.distortion.size()), CV_64F);
  for (size_t i = 0; i < K.distortion.size(); ++i) d.at<double>(0, static_cast<int>(i)) = K.distortion[i];
  return d;
}

BoardPose BoardPoseInCamera(const std::vector<cv::Point2f>& corners, const ChessboardSpec& board,
                            const CameraIntrinsics& K) {
  board.Validate();
  K.Validate();
  GRASPKIT_CHECK_ARG(static_cast<int>(corners.size()) == board.corner_count(), "board pose: expected ",
                     board.corner_count(), " corners, got ", corners.size());
  for (const cv::Point2f& c : corners) {
    GRASPKIT_CHECK_ARG(std::isfinite(c.x) && std::isfinite(c.y), "board pose: a corner is not finite");
  }
  const std::vector<cv::Point3f> object = detail::ObjectPoints(board);
  const cv::Mat camera_matrix = CameraMatrixOf(K);
  const cv::Mat dist = DistortionOf(K);
  cv::Mat rvec, tvec;
  const bool ok =
      cv::solvePnP(object, corners, camera_matrix, dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  GRASPKIT_CHECK_DATA(ok && cv::checkRange(rvec) && cv::checkRange(tvec), "board pose: solvePnP failed");
  GRASPKIT_CHECK_DATA(tvec.at<double>(2, 0) > 0, "board pose: solvePnP put the board behind the camera (z ",
                      tvec.at<double>(2, 0), " m)");
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  BoardPose out;
  out.X_CM = detail::IsometryOf(R, tvec);
  out.rms_px = detail::ReprojectionRms(object, rvec, tvec, camera_matrix, dist, corners);
  return out;
}

}  // namespace graspkit::calibration
