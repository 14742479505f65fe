// graspkit's lens distortion (core, Eigen only) against OpenCV's: cv::projectPoints for the
// forward model, cv::undistortPoints for its inverse.
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "graspkit/core/camera.h"

namespace graspkit {
namespace {

CameraIntrinsics Camera(std::vector<double> distortion) {
  return {615.0, 612.0, 319.5, 239.5, 640, 480, std::move(distortion)};
}

cv::Matx33d CameraMatrix(const CameraIntrinsics& K) { return {K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1}; }

const std::vector<std::vector<double>> kCalibrations{
    {-0.28, 0.09, 0.0012, -0.0008},                      // 4 coefficients
    {-0.28, 0.09, 0.0012, -0.0008, -0.012},              // 5: a webcam-like barrel lens
    {0.59, -2.9, 0.0007, -0.0002, 1.6, 0.47, -2.7, 1.5}  // 8: the rational model (Azure Kinect-like)
};

TEST(DistortionVsOpenCv, ProjectMatchesProjectPoints) {
  for (const std::vector<double>& d : kCalibrations) {
    const CameraIntrinsics K = Camera(d);
    std::vector<cv::Point3d> points;
    for (double y = -0.35; y <= 0.35; y += 0.05) {
      for (double x = -0.5; x <= 0.5; x += 0.05) points.emplace_back(x * 1.3, y * 1.3, 1.3);
    }
    std::vector<cv::Point2d> expected;
    cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), CameraMatrix(K), d, expected);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d px = Project(K, {points[i].x, points[i].y, points[i].z});
      EXPECT_NEAR(px.x(), expected[i].x, 1e-9) << d.size() << " coefficients, point " << i;
      EXPECT_NEAR(px.y(), expected[i].y, 1e-9) << d.size() << " coefficients, point " << i;
    }
  }
}

TEST(DistortionVsOpenCv, UndistortMatchesUndistortPoints) {
  for (const std::vector<double>& d : kCalibrations) {
    const CameraIntrinsics K = Camera(d);
    std::vector<cv::Point2d> raw;
    for (int v = 0; v <= 480; v += 40) {
      for (int u = 0; u <= 640; u += 40) raw.emplace_back(u, v);
    }
    // P = K gives pixels of the ideal camera; enough iterations that OpenCV converges too.
    std::vector<cv::Point2d> expected;
    cv::undistortPoints(raw, expected, CameraMatrix(K), d, cv::noArray(), CameraMatrix(K),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-12));
    for (size_t i = 0; i < raw.size(); ++i) {
      const Eigen::Vector2d ideal = UndistortPixel(K, raw[i].x, raw[i].y);
      EXPECT_NEAR(ideal.x(), expected[i].x, 1e-7) << d.size() << " coefficients, pixel " << raw[i];
      EXPECT_NEAR(ideal.y(), expected[i].y, 1e-7) << d.size() << " coefficients, pixel " << raw[i];
    }
  }
}

}  // namespace
}  // namespace graspkit
