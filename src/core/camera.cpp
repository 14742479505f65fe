#include "graspkit/core/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/LU>

#include "graspkit/core/error.h"
#include "graspkit/core/stats.h"

namespace graspkit {
namespace {

void CheckDistortionSize(const CameraIntrinsics& K) {
  const size_t n = K.distortion.size();
  GRASPKIT_CHECK_ARG(n == 0 || n == 4 || n == 5 || n == 8,
                     "camera distortion must hold 4, 5 or 8 coefficients (OpenCV's order), got ", n);
}

}  // namespace

void CameraIntrinsics::Validate() const {
  GRASPKIT_CHECK_ARG(std::isfinite(fx) && fx > 0, "camera fx must be finite and > 0, got ", fx);
  GRASPKIT_CHECK_ARG(std::isfinite(fy) && fy > 0, "camera fy must be finite and > 0, got ", fy);
  GRASPKIT_CHECK_ARG(std::isfinite(cx), "camera cx must be finite, got ", cx);
  GRASPKIT_CHECK_ARG(std::isfinite(cy), "camera cy must be finite, got ", cy);
  GRASPKIT_CHECK_ARG(width > 0, "camera width must be > 0, got ", width);
  GRASPKIT_CHECK_ARG(height > 0, "camera height must be > 0, got ", height);
  CheckDistortionSize(*this);
  const size_t n = distortion.size();
  for (size_t i = 0; i < n; ++i) {
    GRASPKIT_CHECK_ARG(std::isfinite(distortion[i]), "camera distortion coefficient ", i, " is not finite");
  }
}

DepthReading RobustDepthAt(const DepthImageView& depth, double u, double v,
                           const DepthWindowParams& params) {
  GRASPKIT_CHECK_ARG(depth.data != nullptr && depth.width > 0 && depth.height > 0,
                     "depth image is empty (", depth.width, "x", depth.height, ")");
  GRASPKIT_CHECK_ARG(std::isfinite(u) && std::isfinite(v), "pixel is not finite: (", u, ", ", v, ")");
  const int col = static_cast<int>(std::lround(u));
  const int row = static_cast<int>(std::lround(v));
  GRASPKIT_CHECK_ARG(col >= 0 && col < depth.width && row >= 0 && row < depth.height, "pixel (", u,
                     ", ", v, ") lies outside the ", depth.width, "x", depth.height, " depth image");
  GRASPKIT_CHECK_ARG(params.half_window_px >= 0, "depth window half-size must be >= 0, got ",
                     params.half_window_px);
  GRASPKIT_CHECK_ARG(params.min_depth_m >= 0 && params.max_depth_m > params.min_depth_m,
                     "depth range must satisfy 0 <= min < max, got [", params.min_depth_m, ", ",
                     params.max_depth_m, "]");
  // A window larger than the image is the whole image; clamping first keeps the arithmetic in range.
  const int r = std::min(params.half_window_px, std::max(depth.width, depth.height));
  std::vector<float> valid;
  valid.reserve(static_cast<size_t>(std::min(2 * r + 1, depth.width)) *
                static_cast<size_t>(std::min(2 * r + 1, depth.height)));
  DepthReading out;
  for (int y = std::max(0, row - r); y <= std::min(depth.height - 1, row + r); ++y) {
    for (int x = std::max(0, col - r); x <= std::min(depth.width - 1, col + r); ++x) {
      ++out.window_pixels;
      const float z = depth.at(x, y);
      if (std::isfinite(z) && z > params.min_depth_m && z <= params.max_depth_m) valid.push_back(z);
    }
  }
  out.valid_pixels = static_cast<int>(valid.size());
  if (valid.empty()) return out;
  out.depth_m = Median(std::vector<double>(valid.begin(), valid.end()));
  return out;
}

namespace {

// OpenCV's distortion of normalised coordinates, and optionally its Jacobian d(x'', y'')/d(x, y).
Eigen::Vector2d Distort(const std::vector<double>& c, const Eigen::Vector2d& p, Eigen::Matrix2d* J = nullptr) {
  const double k1 = c[0], k2 = c[1], p1 = c[2], p2 = c[3];
  const double k3 = c.size() > 4 ? c[4] : 0.0;
  const double k4 = c.size() > 5 ? c[5] : 0.0, k5 = c.size() > 5 ? c[6] : 0.0, k6 = c.size() > 5 ? c[7] : 0.0;
  const double x = p.x(), y = p.y(), r2 = x * x + y * y;
  const double a = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double b = 1 + r2 * (k4 + r2 * (k5 + r2 * k6));
  const double g = a / b;
  const Eigen::Vector2d out(x * g + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                            y * g + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
  if (J != nullptr) {
    const double da = k1 + r2 * (2 * k2 + r2 * 3 * k3);
    const double db = k4 + r2 * (2 * k5 + r2 * 3 * k6);
    const double dg = (da * b - a * db) / (b * b);  // dg/d(r²)
    const double cross = 2 * x * y * dg + 2 * p1 * x + 2 * p2 * y;
    *J << g + 2 * x * x * dg + 2 * p1 * y + 6 * p2 * x, cross,  //
        cross, g + 2 * y * y * dg + 6 * p1 * y + 2 * p2 * x;
  }
  return out;
}

}  // namespace

Eigen::Vector2d DistortNormalized(const CameraIntrinsics& K, const Eigen::Vector2d& xy_ideal) {
  GRASPKIT_CHECK_ARG(xy_ideal.allFinite(), "normalised image point is not finite: (", xy_ideal.x(), ", ",
                     xy_ideal.y(), ")");
  CheckDistortionSize(K);
  if (K.distortion.empty()) return xy_ideal;
  return Distort(K.distortion, xy_ideal);
}

Eigen::Vector2d DistortPixel(const CameraIntrinsics& K, double u, double v) {
  GRASPKIT_CHECK_ARG(std::isfinite(u) && std::isfinite(v), "pixel is not finite: (", u, ", ", v, ")");
  CheckDistortionSize(K);
  if (K.distortion.empty()) return {u, v};
  const Eigen::Vector2d d = Distort(K.distortion, {(u - K.cx) / K.fx, (v - K.cy) / K.fy});
  return {K.fx * d.x() + K.cx, K.fy * d.y() + K.cy};
}

Eigen::Vector2d UndistortPixel(const CameraIntrinsics& K, double u, double v) {
  GRASPKIT_CHECK_ARG(std::isfinite(u) && std::isfinite(v), "pixel is not finite: (", u, ", ", v, ")");
  CheckDistortionSize(K);
  if (K.distortion.empty()) return {u, v};
  // Newton's method on Distort(p) = target with a halving line search; it starts at the raw
  // point, as cv::undistortPoints' fixed-point iteration does, but converges in a few steps
  // even for strong distortion. The error is measured in pixels.
  const Eigen::Vector2d target((u - K.cx) / K.fx, (v - K.cy) / K.fy);
  const Eigen::Vector2d f(K.fx, K.fy);
  const double tolerance_px = 1e-9 + 1e-14 * std::max(std::abs(u), std::abs(v));
  auto error_px = [&](const Eigen::Vector2d& residual) { return residual.cwiseProduct(f).norm(); };
  Eigen::Vector2d p = target;
  Eigen::Matrix2d J;
  Eigen::Vector2d residual = Distort(K.distortion, p, &J) - target;
  double err = error_px(residual);
  constexpr int kMaxIterations = 100;
  for (int it = 0; it < kMaxIterations && std::isfinite(err) && err > tolerance_px; ++it) {
    const double det = J.determinant();
    if (!std::isfinite(det) || det == 0.0) break;
    const Eigen::Vector2d step = J.inverse() * residual;
    double t = 1.0;
    Eigen::Matrix2d J_next;
    Eigen::Vector2d next_residual;
    double next_err = std::numeric_limits<double>::infinity();
    for (int halving = 0; halving < 40; ++halving, t *= 0.5) {
      next_residual = Distort(K.distortion, p - t * step, &J_next) - target;
      next_err = error_px(next_residual);
      if (next_err < err) break;
    }
    if (!(next_err < err)) break;
    p -= t * step;
    residual = next_residual;
    J = J_next;
    err = next_err;
  }
  // A solution where the model folds over (det J <= 0) is not the lens's: the map is not
  // invertible there.
  GRASPKIT_CHECK_ARG(std::isfinite(err) && err <= tolerance_px && J.determinant() > 0,
                     "cannot undistort pixel (", u, ", ", v,
                     "): the lens distortion model does not invert there (off by ", err,
                     " px); check the camera's distortion coefficients");
  return {K.fx * p.x() + K.cx, K.fy * p.y() + K.cy};
}

void CheckDistortionInvertible(const CameraIntrinsics& K, double fraction) {
  GRASPKIT_CHECK_ARG(fraction > 0 && fraction <= 1, "image fraction must be in (0, 1], got ", fraction);
  if (K.distortion.empty()) return;
  constexpr int kSteps = 8;
  const auto along = [&](int size, int i) { return (size - 1) * (0.5 + fraction * (double(i) / kSteps - 0.5)); };
  for (int iy = 0; iy <= kSteps; ++iy) {
    for (int ix = 0; ix <= kSteps; ++ix) {
      const double u = along(K.width, ix), v = along(K.height, iy);
      try {
        UndistortPixel(K, u, v);
      } catch (const std::invalid_argument&) {
        std::string coefficients;
        for (double d : K.distortion) coefficients += (coefficients.empty() ? "" : " ") + internal::Concat(d);
        throw std::invalid_argument(internal::Concat("the distortion cannot be undone at pixel (", u, ", ", v,
                                                     ") of the ", K.width, "x", K.height,
                                                     " image: check the distortion coefficients (", coefficients,
                                                     ")"));
      }
    }
  }
}

Eigen::Vector3d Deproject(const CameraIntrinsics& K, double u, double v, double z_m) {
  GRASPKIT_CHECK_ARG(std::isfinite(z_m) && z_m > 0, "depth must be finite and > 0, got ", z_m);
  GRASPKIT_CHECK_ARG(std::isfinite(u) && std::isfinite(v), "pixel is not finite: (", u, ", ", v, ")");
  const Eigen::Vector2d ideal = UndistortPixel(K, u, v);
  return {(ideal.x() - K.cx) / K.fx * z_m, (ideal.y() - K.cy) / K.fy * z_m, z_m};
}

Eigen::Vector2d Project(const CameraIntrinsics& K, const Eigen::Vector3d& p_C) {
  GRASPKIT_CHECK_ARG(p_C.allFinite() && p_C.z() > 0, "point (", p_C.x(), ", ", p_C.y(), ", ",
                     p_C.z(), ") is not in front of the camera");
  if (K.distortion.empty()) return {K.fx * p_C.x() / p_C.z() + K.cx, K.fy * p_C.y() / p_C.z() + K.cy};
  const Eigen::Vector2d d = DistortNormalized(K, {p_C.x() / p_C.z(), p_C.y() / p_C.z()});
  return {K.fx * d.x() + K.cx, K.fy * d.y() + K.cy};
}

}  // namespace graspkit
