#pragma once
/// @file
/// Where objects stand on the platform: an object's footprint, and the three layouts the
/// simulation uses (a grid, side by side, packed at random), all under one gap rule.
///
/// The gap rule: two footprints keep a gap g when one of their four edge normals separates them by
/// more than g (the separating-axis test of the two rectangles, each grown by g / 2). `synth`,
/// `sim clutter`, `sim trials --clutter` and `sim render` all place objects by it. Part of
/// graspkit::sim (Eigen only).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "graspkit/sim/objects.h"

namespace graspkit::sim {

/// The gap `sim render` and `sim trials --clutter` keep between footprints, metres (synth's
/// SynthParams::clearance_m default too).
inline constexpr double kDefaultObjectGap_m = 0.01;

/// The rectangle around an object's geoms seen from above, in its frame O.
struct Footprint {
  Eigen::Vector2d centre_O = Eigen::Vector2d::Zero();  ///< The rectangle's centre in O, metres.
  Eigen::Vector2d half_m = Eigen::Vector2d::Zero();    ///< Half extents along its own axes, metres.
  /// The rectangle's axes turned by this from O's, radians: 0 for FootprintOf's (axis-aligned in
  /// O); a scanned mesh's least rectangle may lie at an angle.
  double yaw_O = 0;
  double area() const { return 4 * half_m.x() * half_m.y(); }
};

/// The axis-aligned (in O) rectangle around the model's primitive geoms seen from above; for a model
/// file (ObjectModel::mjcf) its stand-in box itself, which may lie at an angle.
Footprint FootprintOf(const ObjectModel& model);

/// A pose on the platform, frame P: the object's origin at (x, y), turned by yaw about z.
struct PlanarPose {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

/// A footprint at a pose: its centre and axes in P.
struct PlacedFootprint {
  Eigen::Vector2d centre_P = Eigen::Vector2d::Zero();
  Eigen::Matrix2d R_P = Eigen::Matrix2d::Identity();  ///< Columns: the rectangle's axes in P.
  Eigen::Vector2d half_m = Eigen::Vector2d::Zero();
  /// Half extents along x_P and y_P.
  Eigen::Vector2d Reach() const { return R_P.cwiseAbs() * half_m; }
};

PlacedFootprint PlaceFootprint(const Footprint& f, const PlanarPose& pose);

/// The largest separation of `a` and `b` along one of their edge normals, metres: > 0 apart,
/// ≤ 0 touching or overlapping. Never more than their Euclidean distance.
double FootprintGap(const PlacedFootprint& a, const PlacedFootprint& b);

/// The gap rule: FootprintGap(a, b) > gap_m.
inline bool KeepsGap(const PlacedFootprint& a, const PlacedFootprint& b, double gap_m) {
  return FootprintGap(a, b) > gap_m;
}

/// Whether the footprint lies inside the rectangle ±area_half_m about P's origin.
bool InsideArea(const PlacedFootprint& f, const Eigen::Vector2d& area_half_m);

/// Packed at random: each footprint in turn at the first drawn pose that lies inside the area and
/// keeps the gap to every footprint placed before it.
struct PackParams {
  Eigen::Vector2d area_half_m{0.15, 0.12};  ///< Footprints lie inside ±this, metres. @pre > 0.
  double gap_m = kDefaultObjectGap_m;        ///< @pre ≥ 0.
  int tries_per_object = 100;                ///< Poses drawn for one footprint before it is given up. @pre ≥ 1.
  /// Give up at the first footprint that finds no place (no draws are spent on the rest).
  bool stop_at_first_miss = false;
};

/// The poses of `footprints` packed by `params`, drawing candidate poses from `draw` (the
/// caller's seeded generator: the same draws give the same layout); nullopt for a footprint that
/// found no place (and, with stop_at_first_miss, for every one after it).
std::vector<std::optional<PlanarPose>> PackFootprints(const std::vector<Footprint>& footprints,
                                                      const PackParams& params,
                                                      const std::function<PlanarPose()>& draw);

/// A grid `columns` wide: its columns centred on the origin's x, its first row at the origin's
/// y + pitch_y, the next rows pitch_y further towards −y (`sim render`'s). One object alone stands
/// at the origin.
struct GridParams {
  int columns = 3;  ///< @pre in [1, 16].
  /// The pitch along x and y, metres; none: side by side, the smallest pitch at which the
  /// footprints keep `gap_m` (grown from the widest extent in 5 mm steps). @pre each in (0, 1].
  std::optional<Eigen::Vector2d> pitch_m;
  PlanarPose origin;  ///< Its yaw is every object's.
  double gap_m = kDefaultObjectGap_m;  ///< @pre ≥ 0.
};

/// The offset of the i-th of n grid cells from the origin (zero when n is 1).
Eigen::Vector2d GridOffset(int i, int n, int columns, const Eigen::Vector2d& pitch_m);

/// The models' poses on the grid.
/// @throws std::invalid_argument for a bad field, or when a given pitch puts two footprints
///   closer than the gap (naming both objects and their gap).
std::vector<PlanarPose> GridLayout(const std::vector<ObjectModel>& models, const GridParams& params);

/// The pitch GridLayout uses without one: side by side with the gap kept.
Eigen::Vector2d SideBySidePitch(const std::vector<ObjectModel>& models, const GridParams& params);

}  // namespace graspkit::sim
