#include "graspkit/core/rotated_iou.h"

#include <algorithm>
#include <cmath>

namespace graspkit {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

Polygon CounterClockwise(Polygon p) {
  if (SignedArea(p) < 0.0) std::reverse(p.begin(), p.end());
  return p;
}

Polygon FromGrasp(const Grasp& g) {
  const Corners c = g.ToCorners();
  return Polygon(c.begin(), c.end());
}

}  // namespace

double SignedArea(const Polygon& p) {
  double a = 0.0;
  for (size_t i = 0, n = p.size(); i < n; ++i) a += Cross(p[i], p[(i + 1) % n]);
  return a / 2.0;
}

Polygon ClipConvex(const Polygon& subject, const Polygon& clip) {
  Polygon out = CounterClockwise(subject);
  const Polygon c = CounterClockwise(clip);
  for (size_t i = 0, n = c.size(); i < n && !out.empty(); ++i) {
    const Eigen::Vector2d& a = c[i];
    const Eigen::Vector2d& b = c[(i + 1) % n];
    const Eigen::Vector2d edge = b - a;
    // Inside = left of the edge a→b (the clip polygon is counter-clockwise).
    auto side = [&](const Eigen::Vector2d& p) { return Cross(edge, p - a); };
    Polygon in = std::move(out);
    out.clear();
    for (size_t k = 0, m = in.size(); k < m; ++k) {
      const Eigen::Vector2d& p = in[k];
      const Eigen::Vector2d& q = in[(k + 1) % m];
      const double sp = side(p), sq = side(q);
      if (sp >= 0.0) out.push_back(p);
      if ((sp >= 0.0) != (sq >= 0.0)) {
        const double t = sp / (sp - sq);
        out.push_back(p + t * (q - p));
      }
    }
  }
  return out;
}

double RotatedIoU(const Grasp& a, const Grasp& b) {
  const double area_a = a.w * a.h, area_b = b.w * b.h;
  if (!(area_a > 0.0) || !(area_b > 0.0)) return 0.0;
  // Cheap rejection: centres further apart than the sum of the half-diagonals.
  const double reach = 0.5 * (std::hypot(a.w, a.h) + std::hypot(b.w, b.h));
  if (std::hypot(a.x - b.x, a.y - b.y) >= reach) return 0.0;
  const Polygon inter = ClipConvex(FromGrasp(a), FromGrasp(b));
  if (inter.size() < 3) return 0.0;
  // The overlap cannot exceed the smaller rectangle. Clipping a rectangle 1e125 px long leaves no
  // precision in the clipped points, and the raw area then said IoU(a, b) = 1, IoU(b, a) = 0 for
  // a sliver of area 1e-194 (found by fuzz/rotated_iou_fuzz.cpp).
  const double ai = std::min(std::abs(SignedArea(inter)), std::min(area_a, area_b));
  const double uni = area_a + area_b - ai;
  return uni > 0.0 ? std::clamp(ai / uni, 0.0, 1.0) : 0.0;
}

}  // namespace graspkit
