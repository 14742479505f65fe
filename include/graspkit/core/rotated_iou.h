#pragma once
/// @file
/// Exact intersection-over-union of rotated rectangles by convex polygon clipping
/// (Sutherland–Hodgman); no rasterising. The Jaccard index of paper eq 12.

#include <vector>

#include <Eigen/Core>

#include "graspkit/core/grasp.h"

namespace graspkit {

/// A convex polygon, vertices in order (either orientation).
using Polygon = std::vector<Eigen::Vector2d>;

/// Signed area (positive when counter-clockwise in a y-up frame).
double SignedArea(const Polygon& p);

/// Intersection of two convex polygons. Empty when they do not overlap.
Polygon ClipConvex(const Polygon& subject, const Polygon& clip);

/// The side lengths RotatedIoU computes an overlap for, pixels: outside them a rectangle is a
/// degenerate sliver or beyond any image, and double precision cannot clip it (found by
/// fuzz/rotated_iou_fuzz.cpp).
inline constexpr double kMinIoUSide_px = 1e-6, kMaxIoUSide_px = 1e7;

/// Exact IoU of the two grasp rectangles, in [0, 1], symmetric. Degenerate rectangles (zero area,
/// a side outside [kMinIoUSide_px, kMaxIoUSide_px], a centre farther than kMaxIoUSide_px from
/// the origin) and non-finite ones give 0.
double RotatedIoU(const Grasp& a, const Grasp& b);

}  // namespace graspkit
