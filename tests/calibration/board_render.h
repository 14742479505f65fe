#pragma once
// Synthetic chessboard views for the calibration tests (library and CLI): a board of board.h's
// colours, seen through a pinhole camera with OpenCV's 5-coefficient distortion, rendered by
// tracing each pixel's ray to the board plane (4x4 supersampled, so edges are anti-aliased and
// the corners land where the geometry puts them). Eigen and OpenCV core only.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "graspkit/core/camera.h"
#include "graspkit/core/rotation.h"

namespace graspkit::test {

// The pose at (x, y, z) metres turned by R = Rz(rz) · Ry(ry) · Rx(rx) (RotationFromRpy).
inline Eigen::Isometry3d Pose(double x, double y, double z, double rx, double ry, double rz) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = RotationFromRpy(rx, ry, rz);
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

struct BoardGeometry {
  int cols = 9, rows = 6;  // inner corners
  double square_m = 0.025;
};

inline std::vector<double> Distortion5(const CameraIntrinsics& K) {
  std::vector<double> d = K.distortion;
  d.resize(5, 0.0);
  return d;
}

// Distorted normalised coordinates of the undistorted (x, y) (OpenCV's model).
inline Eigen::Vector2d Distort(const std::vector<double>& d, double x, double y) {
  const double r2 = x * x + y * y;
  const double radial = 1 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  return {x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x),
          y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y};
}

// The pixel of a point in the camera frame.
inline Eigen::Vector2d ProjectWithDistortion(const CameraIntrinsics& K, const Eigen::Vector3d& p_C) {
  const Eigen::Vector2d xd = Distort(Distortion5(K), p_C.x() / p_C.z(), p_C.y() / p_C.z());
  return {K.fx * xd.x() + K.cx, K.fy * xd.y() + K.cy};
}

// The pixels of corner (i, j) of the board, in corner-index order.
inline std::vector<Eigen::Vector2d> ProjectCorners(const BoardGeometry& b, const CameraIntrinsics& K,
                                                   const Eigen::Isometry3d& X_CM) {
  std::vector<Eigen::Vector2d> px;
  for (int j = 0; j < b.rows; ++j)
    for (int i = 0; i < b.cols; ++i)
      px.push_back(ProjectWithDistortion(K, X_CM * Eigen::Vector3d(i * b.square_m, j * b.square_m, 0)));
  return px;
}

// A grey CV_8UC1 image of the board: black squares 30, white 225, a white margin of one square
// around the board, background 110. 16 samples a pixel on a rook pattern (every sample on its own
// row and column), so an edge along x or y is placed to 1/16 pixel.
inline cv::Mat RenderBoard(const BoardGeometry& b, const CameraIntrinsics& K, const Eigen::Isometry3d& X_CM) {
  const std::vector<double> d = Distortion5(K);
  const bool distorted = std::any_of(d.begin(), d.end(), [](double c) { return c != 0; });
  const Eigen::Isometry3d X_MC = X_CM.inverse();
  const Eigen::Vector3d& o = X_MC.translation();
  const double s = b.square_m;
  cv::Mat img(K.height, K.width, CV_8UC1);
  constexpr int kSamples = 16;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      double sum = 0;
      for (int k = 0; k < kSamples; ++k) {
        const double xd = (u - 0.5 + (k + 0.5) / kSamples - K.cx) / K.fx;
        const double yd = (v - 0.5 + ((5 * k) % kSamples + 0.5) / kSamples - K.cy) / K.fy;
        double x = xd, y = yd;
        for (int it = 0; distorted && it < 8; ++it) {  // undistort by fixed-point iteration
          const Eigen::Vector2d e = Distort(d, x, y) - Eigen::Vector2d(xd, yd);
          x -= e.x();
          y -= e.y();
        }
        const Eigen::Vector3d dir = X_MC.linear() * Eigen::Vector3d(x, y, 1);
        double grey = 110;
        if (dir.z() * o.z() < 0) {
          const double t = -o.z() / dir.z();
          const double px = o.x() + t * dir.x(), py = o.y() + t * dir.y();
          if (px >= -s && px < b.cols * s && py >= -s && py < b.rows * s) {
            const int a = static_cast<int>(std::floor(px / s)) + 1;
            const int bb = static_cast<int>(std::floor(py / s)) + 1;
            grey = (a + bb) % 2 == 0 ? 30 : 225;
          } else if (px >= -2 * s && px < (b.cols + 1) * s && py >= -2 * s && py < (b.rows + 1) * s) {
            grey = 225;
          }
        }
        sum += grey;
      }
      img.at<unsigned char>(v, u) = cv::saturate_cast<unsigned char>(sum / kSamples);
    }
  }
  return img;
}

// The board at `distance_m` from the camera, its centre offset by (dx, dy) metres in the image
// plane, turned by `roll` about the optical axis and tilted by (tilt_x, tilt_y) (radians).
inline Eigen::Isometry3d BoardPose(const BoardGeometry& b, double distance_m, double dx, double dy,
                                   double roll, double tilt_x, double tilt_y) {
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  X_CM.linear() = (Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(tilt_y, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  const Eigen::Vector3d centre_M((b.cols - 1) * b.square_m / 2, (b.rows - 1) * b.square_m / 2, 0);
  X_CM.translation() = Eigen::Vector3d(dx, dy, distance_m) - X_CM.linear() * centre_M;
  return X_CM;
}

// `n` varied, fully visible poses for a 640x480 camera with fx ≈ 600 (seeded).
inline std::vector<Eigen::Isometry3d> VariedBoardPoses(const BoardGeometry& b, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> tilt(-0.45, 0.45), roll(-0.5, 0.5), off(-0.03, 0.03),
      dist(0.5, 0.65);
  std::vector<Eigen::Isometry3d> out;
  for (int k = 0; k < n; ++k)
    out.push_back(BoardPose(b, dist(rng), off(rng), off(rng), roll(rng), tilt(rng), tilt(rng)));
  return out;
}

inline CameraIntrinsics TestCamera(bool distorted) {
  CameraIntrinsics K;
  K.fx = 610;
  K.fy = 605;
  K.cx = 322.5;
  K.cy = 237.5;
  K.width = 640;
  K.height = 480;
  if (distorted) K.distortion = {-0.12, 0.06, 0.0008, -0.0005, 0.0};
  return K;
}

}  // namespace graspkit::test
