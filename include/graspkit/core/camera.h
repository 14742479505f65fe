#pragma once
/// @file
/// Pinhole camera: intrinsics (paper eq 2), robust depth at a pixel and deprojection
/// (eqs 3-4). Frames: C is the camera (x right, y down, z along the optical axis, metres).

#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace graspkit {

/// Pinhole intrinsics K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (eq 2), in pixels.
struct CameraIntrinsics {
  double fx = 0.0;   ///< @pre > 0, finite.
  double fy = 0.0;   ///< @pre > 0, finite.
  double cx = 0.0;   ///< Principal point column. @pre finite.
  double cy = 0.0;   ///< Principal point row. @pre finite.
  int width = 0;     ///< Image width, pixels. @pre > 0.
  int height = 0;    ///< Image height, pixels. @pre > 0.
  /// Lens distortion in OpenCV's order (k1, k2, p1, p2[, k3[, k4, k5, k6]]); empty = none.
  /// @pre empty or 4, 5 or 8 finite numbers.
  std::vector<double> distortion;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// A read-only view of a float32 depth image in metres (row-major). Non-owning.
struct DepthImageView {
  const float* data = nullptr;
  int width = 0;
  int height = 0;
  std::size_t row_stride = 0;  ///< Elements (not bytes) between rows; 0 means `width`.

  float at(int col, int row) const {
    return data[static_cast<std::size_t>(row) * (row_stride ? row_stride : width) + col];
  }
};

/// Parameters of the robust depth lookup.
struct DepthWindowParams {
  int half_window_px = 3;   ///< Window is (2r+1)². @pre ≥ 0.
  double min_depth_m = 0.05;  ///< Depths at or below this are invalid (0 = hole). @pre ≥ 0.
  double max_depth_m = 10.0;  ///< Depths above this are invalid. @pre > min_depth_m.
};

/// The depth at a pixel: the median of the valid depths in a window (SPEC §2).
struct DepthReading {
  std::optional<double> depth_m;  ///< Empty when no pixel of the window holds a valid depth.
  int valid_pixels = 0;           ///< Valid (finite, in range) pixels used.
  int window_pixels = 0;          ///< Pixels of the window inside the image.
  explicit operator bool() const { return depth_m.has_value(); }
};

/// Robust depth at pixel (u, v) (column, row; rounded to the nearest pixel).
/// @throws std::invalid_argument when the view is empty, (u, v) is not finite or lies outside
///   the image, or the parameters are out of range.
DepthReading RobustDepthAt(const DepthImageView& depth, double u, double v,
                           const DepthWindowParams& params = {});

/// Applies the lens distortion to normalised image coordinates (x, y) = (X/Z, Y/Z) of an ideal
/// pinhole camera: OpenCV's model (k1, k2, p1, p2[, k3[, k4, k5, k6]]),
///   x'' = x·(1 + k1·r² + k2·r⁴ + k3·r⁶) / (1 + k4·r² + k5·r⁴ + k6·r⁶) + 2·p1·x·y + p2·(r² + 2·x²),
///   y'' = y·(same ratio) + p1·(r² + 2·y²) + 2·p2·x·y,  r² = x² + y².
/// The identity when K has no distortion.
/// @throws std::invalid_argument when `xy_ideal` is not finite, or K.distortion has not 0, 4, 5
///   or 8 coefficients.
Eigen::Vector2d DistortNormalized(const CameraIntrinsics& K, const Eigen::Vector2d& xy_ideal);

/// The pixel at which the real (distorted) camera sees what an ideal pinhole camera with the same
/// fx, fy, cx, cy sees at (u, v): DistortNormalized between the two pixel maps. The identity
/// when K has no distortion.
/// @throws std::invalid_argument as DistortNormalized (the message names the pixel).
Eigen::Vector2d DistortPixel(const CameraIntrinsics& K, double u, double v);

/// The inverse of DistortPixel: the pixel an ideal pinhole camera with the same fx, fy, cx, cy
/// would have seen for the raw pixel (u, v) of the real camera (what cv::undistortPoints
/// computes, with P = K). Solved by Newton's method from (u, v) to 1e-9 px; the identity when K
/// has no distortion.
/// @throws std::invalid_argument when (u, v) is not finite, or the iteration does not converge
///   there (the distortion model folds over or diverges at that pixel; the message names it).
Eigen::Vector2d UndistortPixel(const CameraIntrinsics& K, double u, double v);

/// Checks that K's distortion can be undone over the central `fraction` of its image (each side
/// that fraction of the image's, about the image centre; 1 = all of it, corners included):
/// UndistortPixel on a 9 × 9 grid spanning it. Nothing to check without distortion. A polynomial
/// fitted to views that missed the image's corners may fold over there and still be the lens
/// everywhere else; one that folds over near the centre is no lens.
/// @pre fraction in (0, 1].
/// @throws std::invalid_argument "the distortion cannot be undone at pixel (u, v) of the W×H image
///   ..." naming the first pixel where it cannot and the coefficients.
void CheckDistortionInvertible(const CameraIntrinsics& K, double fraction = 1.0);

/// Deprojects the raw pixel (u, v) at depth Z: with (u', v') = UndistortPixel(K, u, v) (the
/// identity without distortion), p_C = ((u' − cx)/fx · Z, (v' − cy)/fy · Z, Z) (eqs 3-4).
/// @throws std::invalid_argument when Z is not finite and positive, or as UndistortPixel.
Eigen::Vector3d Deproject(const CameraIntrinsics& K, double u, double v, double z_m);

/// Projects a point in the camera frame to the raw pixel of the real camera: the ideal pixel
/// (fx·X/Z + cx, fy·Y/Z + cy) with the lens distortion applied (DistortNormalized). The inverse
/// of Deproject at the point's Z. @pre p_C.z() > 0.
/// @throws std::invalid_argument when the point is not in front of the camera.
Eigen::Vector2d Project(const CameraIntrinsics& K, const Eigen::Vector3d& p_C);

}  // namespace graspkit
