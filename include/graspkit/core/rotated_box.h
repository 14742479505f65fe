#pragma once
/// @file
/// Stage 2 of the paper (§2.4, SPEC §4): the rotated object box of R-CenterNet, the fine angle θ2
/// read off its corners (eqs 7-10), and the fusion of θ2 with stage 1's coarse angle θ1 (eq 11).
/// Eigen only.

#include <optional>

#include <Eigen/Core>

#include "graspkit/core/grasp.h"

namespace graspkit {

/// A rotated rectangle around an object, in image pixels (x right, y down).
///
/// Same angle convention as Grasp: θ is the direction of the side of length `w` against the
/// image x axis, counter-clockwise on screen (atan2(−dy, dx)), in [−π/2, π/2). No ordering of w
/// and h is implied; LongSideAngle gives the object's axis.
struct RotatedBox {
  double x = 0.0;      ///< Centre column, px.
  double y = 0.0;      ///< Centre row, px.
  double w = 0.0;      ///< Side along θ, px. @pre ≥ 0.
  double h = 0.0;      ///< The other side, px. @pre ≥ 0.
  double theta = 0.0;  ///< Radians, in [−π/2, π/2).
  double score = 0.0;  ///< Detector confidence (0 for labels).

  /// True when all five geometric numbers are finite.
  bool IsFinite() const;
  /// Corners A1..A4 in order around the box: A1→A2 along θ (length w), A2→A3 the other side.
  Corners ToCorners() const;
  /// Whether the pixel (u, v) lies inside or on the box (edges count as inside, up to rounding).
  bool Contains(double u, double v) const;
  /// Area w·h, px².
  double Area() const { return w * h; }
};

/// θ2 of eqs 7-10 from the corners A1..A4 of a rotated box (image pixels, y down), in degrees:
/// L1 = |A1A2|, L2 = |A2A3|; with α = atan(|(y2 − y3)/(x2 − x3)|) in degrees,
/// θ2 = α when L2 > L1 (eq 9) and 90° + α when L2 < L1 (eq 10).
/// The paper leaves out x2 = x3 (side A2A3 vertical): then θ2 = 90° when L2 > L1 and 0° when
/// L2 < L1 (the limits of eqs 9-10 written on the same axis). L1 = L2 (a square) has no long side:
/// θ2 follows eq 10. The result is in [0°, 180°).
///
/// What the value means: eqs 9-10 measure the angle of the long side A2A3 (or A1A2) with the
/// image x axis as an *unsigned* slope, so they fold mirror-image boxes onto one value. This
/// function returns the paper's formula as written; FineAngleDeg gives the signed direction of
/// the box's short side, which is what the gripper closes along.
/// @throws std::invalid_argument when a corner is not finite.
double Eq7To10AngleDeg(const Corners& corners);

/// The closing direction a box asks for, in degrees in [−90°, 90°): the direction of its short
/// side (a two-finger gripper closes across the object), in Grasp's convention (counter-clockwise
/// on screen). This is θ2 as the fusion uses it. A square box gives the direction of its `h` side.
double FineAngleDeg(const RotatedBox& box);

/// |a − b| modulo 180°, in [0°, 90°]: the difference of two undirected angles (degrees), e.g.
/// 89° and −89° differ by 2°.
double AngleDifferenceMod180Deg(double a_deg, double b_deg);

/// The outcome of eq 11 for one object.
struct AngleFusion {
  double theta_deg = 0.0;  ///< The angle to use: θ2 when fused, else θ1 (degrees, [−90°, 90°)).
  bool fused = false;      ///< Whether θ2 replaced θ1.
  double difference_deg = 0.0;  ///< |θ2 − θ1| modulo 180° (0 without a box).
  bool centre_inside = false;   ///< Whether the stage-1 centre lies inside the box.
};

/// Eq 11: θ = θ2 when |θ2 − θ1| ≤ T (modulo 180°) and the stage-1 grasp centre (u, v) lies inside
/// the stage-2 box S; otherwise θ = θ1. θ2 is FineAngleDeg(box). Without a box, θ1.
/// The angle returned is wrapped into [−90°, 90°); a difference of exactly T fuses (up to 1e-9°
/// of rounding); the centre test is RotatedBox::Contains (a centre on the edge is inside).
/// @param theta1_deg stage 1's (bin centre) angle, degrees.
/// @param tolerance_deg T, degrees: the coarse bin width (10° for 18 bins). @pre ≥ 0.
/// @throws std::invalid_argument for a negative or non-finite tolerance, a non-finite θ1 or
///   centre, or a box that is not finite or has a negative side (each message names the value).
AngleFusion FuseAngles(double theta1_deg, double u, double v, const std::optional<RotatedBox>& box,
                       double tolerance_deg);

/// The grasp `g` with its angle replaced by `theta_deg`, wrapped into [−π/2, π/2) (centre, sizes
/// and score kept).
Grasp WithAngleDeg(Grasp g, double theta_deg);

}  // namespace graspkit
