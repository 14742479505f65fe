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
  // Slivers and giants (a side outside [1e-6, 1e7] px, a centre beyond 1e7 px: no real grasp)
  // and non-finite values:
  // double precision cannot clip them, so they overlap nothing.
  for (const double side : {a.w, a.h, b.w, b.h}) {
    if (!(side >= kMinIoUSide_px && side <= kMaxIoUSide_px)) return 0.0;
  }
  for (const double c : {a.x, a.y, b.x, b.y}) {
    if (!(std::abs(c) <= kMaxIoUSide_px)) return 0.0;  // centres beyond 1e7 px: no precision left
  }
  if (!std::isfinite(a.theta) || !std::isfinite(b.theta)) return 0.0;
  // Cheap rejection: centres further apart than the sum of the half-diagonals.
  const double reach = 0.5 * (std::hypot(a.w, a.h) + std::hypot(b.w, b.h));
  if (std::hypot(a.x - b.x, a.y - b.y) >= reach) return 0.0;
  const Polygon inter = ClipConvex(FromGrasp(a), FromGrasp(b));
  if (inter.size() < 3) return 0.0;
  // Bounds the clipped area cannot exceed: the smaller rectangle, and either rectangle's short
  // side times the other's diagonal (a convex set inside a strip of width t is at most t times
  // its diameter). Clipping a rectangle 1e63 px long leaves no precision in the clipped points,
  // and the raw area said IoU(a, b) = 1 (or 0.0013) and IoU(b, a) = 0 for such slivers (found by
  // fuzz/rotated_iou_fuzz.cpp; fuzz/regressions/rotated_iou/).
  const double strip_bound =
      std::min(std::min(a.w, a.h) * std::hypot(b.w, b.h), std::min(b.w, b.h) * std::hypot(a.w, a.h));
  const double ai = std::min({std::abs(SignedArea(inter)), area_a, area_b, strip_bound});
  const double uni = area_a + area_b - ai;
  const double iou = ai / uni;
  return uni > 0.0 && std::isfinite(iou) ? std::clamp(iou, 0.0, 1.0) : 0.0;
}

}  // namespace graspkit
