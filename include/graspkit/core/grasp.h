#pragma once
/// @file
/// The 5-D grasp rectangle g = (x, y, w, h, θ) (paper eq 1, SPEC §1).

#include <array>
#include <string>

#include <Eigen/Core>

namespace graspkit {

/// Four corners of a grasp rectangle in pixel coordinates (image x right, y down), in the
/// Cornell order: corner 0 → 1 is the opening edge (length w), 1 → 2 the jaw edge (length h).
using Corners = std::array<Eigen::Vector2d, 4>;

/// A grasp rectangle in the image.
///
/// Convention (GG-CNN / GR-ConvNet): θ is the angle of the opening edge (corner 0 → corner 1)
/// against the image x axis, counter-clockwise as seen on screen, i.e. atan2(−dy, dx) with
/// image y pointing down; it lives in [−π/2, π/2) with period π.
struct Grasp {
  double x = 0.0;      ///< Centre column, pixels.
  double y = 0.0;      ///< Centre row, pixels.
  double w = 0.0;      ///< Opening: the side along the closing direction, pixels. @pre w ≥ 0.
  double h = 0.0;      ///< Jaw (plate) size, pixels. @pre h ≥ 0.
  double theta = 0.0;  ///< Opening direction, radians, in [−π/2, π/2).
  double score = 0.0;  ///< Detector confidence (not part of the geometry; 0 for labels).

  /// True when all five numbers are finite.
  bool IsFinite() const;

  /// The corners in Cornell order.
  Corners ToCorners() const;

  /// Builds a grasp from 4 Cornell corners. Centre = mean of the corners; w, h = the means of
  /// the two opposite opening and jaw edges (Cornell labels are not exact rectangles);
  /// θ from the first edge.
  /// @throws std::invalid_argument when a corner is not finite (names it).
  static Grasp FromCorners(const Corners& c);

  /// Unit vector of the opening direction in pixel coordinates (x right, y down).
  Eigen::Vector2d OpeningDirection() const;
};

/// "x y w h θ°" for messages.
std::string ToString(const Grasp& g);

}  // namespace graspkit
