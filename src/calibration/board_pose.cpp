#include "graspkit/calibration/board_pose.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "graspkit/core/error.h"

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
  std::vector<cv::Point3f> object;
  for (const Eigen::Vector3d& p : BoardCornerPositions(board)) object.emplace_back(p.x(), p.y(), p.z());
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
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.X_CM.linear()(r, c) = R.at<double>(r, c);
    out.X_CM.translation()[r] = tvec.at<double>(r, 0);
  }
  std::vector<cv::Point2f> projected;
  cv::projectPoints(object, rvec, tvec, camera_matrix, dist, projected);
  double sum = 0;
  for (size_t k = 0; k < projected.size(); ++k) {
    const cv::Point2f d = projected[k] - corners[k];
    sum += d.dot(d);
  }
  out.rms_px = std::sqrt(sum / projected.size());
  return out;
}

}  // namespace graspkit::calibration
