#pragma once
// Internal to graspkit::calibration: what its sources share between OpenCV's and our types.
#include <cmath>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "graspkit/calibration/board.h"

namespace graspkit::calibration::detail {

// The board's inner corners in M (BoardCornerPositions) as OpenCV's object points.
inline std::vector<cv::Point3f> ObjectPoints(const ChessboardSpec& board) {
  std::vector<cv::Point3f> object;
  for (const Eigen::Vector3d& p : BoardCornerPositions(board)) object.emplace_back(p.x(), p.y(), p.z());
  return object;
}

// A rotation (3×3, CV_64F) and translation (3×1) as one transform, and back.
inline Eigen::Isometry3d IsometryOf(const cv::Mat& R, const cv::Mat& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = R.at<double>(r, c);
    X.translation()[r] = t.at<double>(r, 0);
  }
  return X;
}
inline cv::Mat RotationMat(const Eigen::Isometry3d& X) {
  cv::Mat R(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = X.linear()(r, c);
  return R;
}
inline cv::Mat TranslationMat(const Eigen::Isometry3d& X) {
  return (cv::Mat_<double>(3, 1) << X.translation().x(), X.translation().y(), X.translation().z());
}

// RMS distance, pixels, between `corners` and the object points projected from the board pose
// (rvec, tvec) through the camera.
inline double ReprojectionRms(const std::vector<cv::Point3f>& object, const cv::Mat& rvec, const cv::Mat& tvec,
                              const cv::Mat& camera_matrix, const cv::Mat& dist,
                              const std::vector<cv::Point2f>& corners) {
  std::vector<cv::Point2f> projected;
  cv::projectPoints(object, rvec, tvec, camera_matrix, dist, projected);
  double sum = 0;
  for (size_t k = 0; k < projected.size(); ++k) {
    const cv::Point2f d = projected[k] - corners[k];
    sum += d.dot(d);
  }
  return std::sqrt(sum / projected.size());
}

}  // namespace graspkit::calibration::detail
