#include "graspkit/core/grasp_refinement.h"

#include <algorithm>
#include <cmath>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"

namespace graspkit {

std::optional<double> PixelMoments::ClosingAngle(double min_pixels, double min_elongation) const {
  GRASPKIT_CHECK_ARG(min_elongation >= 1, "min_elongation must be >= 1, got ", min_elongation);
  if (n < std::max(min_pixels, 3.0)) return std::nullopt;
  const double mu = su / n, mv = sv / n;
  const double cuu = suu / n - mu * mu, cvv = svv / n - mv * mv, cuv = suv / n - mu * mv;
  // Eigenvalues of the covariance: the spreads along and across the long axis.
  const double mean = 0.5 * (cuu + cvv), half = std::hypot(0.5 * (cuu - cvv), cuv);
  const double along = mean + half, across = std::max(mean - half, 1e-12);
  if (along < min_elongation * min_elongation * across) return std::nullopt;
  // The long axis at φ = atan2(dy, dx) in image pixels (y down); the closing direction is across
  // it, and Grasp's θ counts counter-clockwise on screen: θ = −(φ + 90°).
  const double phi = 0.5 * std::atan2(2 * cuv, cuu - cvv);
  return WrapHalfPi(-(phi + kPi / 2));
}

Grasp CentreOnChord(const Grasp& g, const std::function<bool(double u, double v)>& on_object, double max_reach_w) {
  GRASPKIT_CHECK_ARG(std::isfinite(max_reach_w) && max_reach_w > 0, "max_reach_w must be > 0, got ", max_reach_w);
  if (!g.IsFinite() || !(g.w > 0) || !on_object(g.x, g.y)) return g;
  const Eigen::Vector2d o = g.OpeningDirection();
  const double limit = max_reach_w * g.w, step = 0.5;
  double reach[2] = {0, 0};
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    double t = 0;
    while (t + step <= limit && on_object(g.x + sign * (t + step) * o.x(), g.y + sign * (t + step) * o.y())) t += step;
    reach[side] = t;
  }
  if (reach[0] + step > limit && reach[1] + step > limit) return g;  // the chord runs past both reaches
  Grasp out = g;
  const double shift = 0.5 * (reach[0] - reach[1]);
  out.x += shift * o.x();
  out.y += shift * o.y();
  return out;
}

MaskRefinement RefineOnMask(const Grasp& g, const PixelMoments& moments,
                            const std::function<bool(double u, double v)>& on_object, double tolerance_deg) {
  GRASPKIT_CHECK_ARG(std::isfinite(tolerance_deg) && tolerance_deg >= 0, "the refinement tolerance must be >= 0 degrees, got ",
                     tolerance_deg);
  MaskRefinement r;
  r.grasp = g;
  if (const std::optional<double> closing = moments.ClosingAngle()) {
    r.theta3_deg = RadToDeg(*closing);
    if (g.IsFinite() && RadToDeg(GraspAngleDistance(g.theta, *closing)) <= tolerance_deg + 1e-9) {
      r.grasp.theta = *closing;
      r.angle_replaced = true;
    }
  }
  r.grasp = CentreOnChord(r.grasp, on_object);
  return r;
}

}  // namespace graspkit
