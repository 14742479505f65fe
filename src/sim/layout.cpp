#include "graspkit/sim/layout.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "graspkit/core/error.h"

namespace graspkit::sim {
namespace {

using Eigen::Matrix2d;
using Eigen::Vector2d;

Matrix2d Rotation(double yaw) {
  Matrix2d R;
  R << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  return R;
}

// The first pair of `placed` that breaks the gap rule, or (-1, -1).
std::pair<int, int> FirstTooClose(const std::vector<PlacedFootprint>& placed, double gap_m) {
  for (size_t i = 0; i < placed.size(); ++i) {
    for (size_t j = i + 1; j < placed.size(); ++j) {
      if (!KeepsGap(placed[i], placed[j], gap_m)) return {static_cast<int>(i), static_cast<int>(j)};
    }
  }
  return {-1, -1};
}

std::vector<PlacedFootprint> PlaceOnGrid(const std::vector<ObjectModel>& models, const GridParams& p,
                                         const Vector2d& pitch, std::vector<PlanarPose>* poses) {
  std::vector<PlacedFootprint> placed;
  const int n = static_cast<int>(models.size());
  for (int i = 0; i < n; ++i) {
    const Vector2d d = GridOffset(i, n, p.columns, pitch);
    const PlanarPose pose{p.origin.x_m + d.x(), p.origin.y_m + d.y(), p.origin.yaw_rad};
    if (poses) poses->push_back(pose);
    placed.push_back(PlaceFootprint(FootprintOf(models[i]), pose));
  }
  return placed;
}

void CheckGrid(const GridParams& p) {
  GRASPKIT_CHECK_ARG(p.columns >= 1 && p.columns <= 16, "grid columns must be in [1, 16], got ", p.columns);
  GRASPKIT_CHECK_ARG(std::isfinite(p.gap_m) && p.gap_m >= 0, "gap must be >= 0 m, got ", p.gap_m);
  if (p.pitch_m) {
    GRASPKIT_CHECK_ARG(p.pitch_m->allFinite() && p.pitch_m->minCoeff() > 0 && p.pitch_m->maxCoeff() <= 1.0,
                       "each grid pitch must be in (0, 1] m, got (", p.pitch_m->x(), ", ", p.pitch_m->y(), ")");
  }
}

}  // namespace

Footprint FootprintOf(const ObjectModel& m) {
  if (!m.mjcf.empty() && m.geoms.size() == 1) {
    // A model file's stand-in box is its meshes' least rectangle, at its angle (object_set.h).
    const PrimitiveGeom& g = m.geoms[0];
    Footprint f;
    f.centre_O = g.p_O.head<2>();
    f.half_m = g.size.head<2>();
    f.yaw_O = g.yaw;
    return f;
  }
  Vector2d lo = Vector2d::Constant(1e9), hi = Vector2d::Constant(-1e9);
  auto add = [&](const Vector2d& p, const Vector2d& r) {
    lo = lo.cwiseMin(p - r);
    hi = hi.cwiseMax(p + r);
  };
  for (const PrimitiveGeom& g : m.geoms) {
    switch (g.type) {
      case PrimitiveType::kBox:
      case PrimitiveType::kEllipsoid: {
        const double c = std::abs(std::cos(g.yaw)), s = std::abs(std::sin(g.yaw));
        add(g.p_O.head<2>(), Vector2d(c * g.size.x() + s * g.size.y(), s * g.size.x() + c * g.size.y()));
        break;
      }
      case PrimitiveType::kSphere:
        add(g.p_O.head<2>(), Vector2d::Constant(g.size.x()));
        break;
      case PrimitiveType::kCapsule:
      case PrimitiveType::kCylinder:
        add(g.from_O.head<2>(), Vector2d::Constant(g.size.x()));
        add(g.to_O.head<2>(), Vector2d::Constant(g.size.x()));
        break;
    }
  }
  Footprint f;
  f.centre_O = (lo + hi) / 2;
  f.half_m = (hi - lo) / 2;
  return f;
}

PlacedFootprint PlaceFootprint(const Footprint& f, const PlanarPose& pose) {
  PlacedFootprint b;
  const Matrix2d R = Rotation(pose.yaw_rad);
  b.centre_P = Vector2d(pose.x_m, pose.y_m) + R * f.centre_O;
  b.R_P = f.yaw_O != 0 ? Rotation(pose.yaw_rad + f.yaw_O) : R;
  b.half_m = f.half_m;
  return b;
}

double FootprintGap(const PlacedFootprint& a, const PlacedFootprint& b) {
  const Vector2d d = b.centre_P - a.centre_P;
  double gap = -1e300;
  for (const PlacedFootprint* box : {&a, &b}) {
    for (int k = 0; k < 2; ++k) {
      const Vector2d axis = box->R_P.col(k);
      const double ra = std::abs(axis.dot(a.R_P.col(0))) * a.half_m.x() + std::abs(axis.dot(a.R_P.col(1))) * a.half_m.y();
      const double rb = std::abs(axis.dot(b.R_P.col(0))) * b.half_m.x() + std::abs(axis.dot(b.R_P.col(1))) * b.half_m.y();
      gap = std::max(gap, std::abs(axis.dot(d)) - ra - rb);
    }
  }
  return gap;
}

bool InsideArea(const PlacedFootprint& f, const Vector2d& area_half_m) {
  return (f.centre_P.cwiseAbs() + f.Reach() - area_half_m).maxCoeff() <= 0;
}

std::vector<std::optional<PlanarPose>> PackFootprints(const std::vector<Footprint>& footprints, const PackParams& p,
                                                      const std::function<PlanarPose()>& draw) {
  GRASPKIT_CHECK_ARG(p.area_half_m.allFinite() && p.area_half_m.minCoeff() > 0, "packed area must be > 0, got (",
                     p.area_half_m.x(), ", ", p.area_half_m.y(), ")");
  GRASPKIT_CHECK_ARG(std::isfinite(p.gap_m) && p.gap_m >= 0, "gap must be >= 0 m, got ", p.gap_m);
  GRASPKIT_CHECK_ARG(p.tries_per_object >= 1, "tries per object must be >= 1, got ", p.tries_per_object);
  std::vector<std::optional<PlanarPose>> out;
  std::vector<PlacedFootprint> placed;
  for (const Footprint& f : footprints) {
    if (p.stop_at_first_miss && !out.empty() && !out.back()) {
      out.emplace_back();
      continue;
    }
    std::optional<PlanarPose> pose;
    for (int t = 0; t < p.tries_per_object && !pose; ++t) {
      const PlanarPose candidate = draw();
      const PlacedFootprint b = PlaceFootprint(f, candidate);
      if (!InsideArea(b, p.area_half_m)) continue;
      if (std::any_of(placed.begin(), placed.end(), [&](const PlacedFootprint& o) { return !KeepsGap(o, b, p.gap_m); }))
        continue;
      placed.push_back(b);
      pose = candidate;
    }
    out.push_back(pose);
  }
  return out;
}

Vector2d GridOffset(int i, int n, int columns, const Vector2d& pitch) {
  if (n <= 1) return Vector2d::Zero();
  const int col = i % columns, row = i / columns;
  return {pitch.x() * (col - 0.5 * (columns - 1)), pitch.y() * (1 - row)};
}

Vector2d SideBySidePitch(const std::vector<ObjectModel>& models, const GridParams& p) {
  CheckGrid(p);
  // The widest extent about the object's origin along each axis, plus the gap; then grown until
  // every pair keeps the gap (the rule measures along the rectangles' own axes).
  Vector2d pitch = Vector2d::Constant(0.005);
  for (const ObjectModel& m : models) {
    const PlacedFootprint f = PlaceFootprint(FootprintOf(m), {0, 0, p.origin.yaw_rad});
    pitch = pitch.cwiseMax(2 * (f.centre_P.cwiseAbs() + f.Reach()) + Vector2d::Constant(p.gap_m));
  }
  for (int k = 0; k < 400; ++k) {
    if (FirstTooClose(PlaceOnGrid(models, p, pitch, nullptr), p.gap_m).first < 0) break;
    pitch += Vector2d::Constant(0.005);
  }
  return pitch;
}

std::vector<PlanarPose> GridLayout(const std::vector<ObjectModel>& models, const GridParams& p) {
  CheckGrid(p);
  const Vector2d pitch = p.pitch_m ? *p.pitch_m : SideBySidePitch(models, p);
  std::vector<PlanarPose> poses;
  const std::vector<PlacedFootprint> placed = PlaceOnGrid(models, p, pitch, &poses);
  const auto [i, j] = FirstTooClose(placed, p.gap_m);
  GRASPKIT_CHECK_ARG(i < 0, "at a pitch of (", pitch.x(), ", ", pitch.y(), ") m the ", models[i].name, " and the ",
                     models[j].name, " come ", std::max(0.0, FootprintGap(placed[i], placed[j])),
                     " m apart, less than the ", p.gap_m, " m gap");
  return poses;
}

}  // namespace graspkit::sim
