#include "graspkit/core/rotated_box.h"

#include <cmath>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"

namespace graspkit {
namespace {

// Degrees wrapped into [−90°, 90°) (period 180°), in degrees so that values in range stay exact.
double WrapHalfTurnDeg(double deg) {
  double t = std::fmod(deg + 90.0, 180.0);
  if (t < 0.0) t += 180.0;
  const double r = t - 90.0;
  return r >= 90.0 ? r - 180.0 : r;
}

// Unit vectors of the box's sides in pixel space (x right, y down): `a` along θ (side w), `b`
// along the other side (h); the same frame as Grasp::ToCorners.
Eigen::Vector2d SideW(double theta) { return {std::cos(theta), -std::sin(theta)}; }
Eigen::Vector2d SideH(double theta) { return {std::sin(theta), std::cos(theta)}; }

}  // namespace

bool RotatedBox::IsFinite() const {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(w) && std::isfinite(h) && std::isfinite(theta);
}

Corners RotatedBox::ToCorners() const {
  const Eigen::Vector2d c(x, y);
  const Eigen::Vector2d d = SideW(theta) * (w / 2.0);
  const Eigen::Vector2d j = SideH(theta) * (h / 2.0);
  return {c - d - j, c + d - j, c + d + j, c - d + j};
}

bool RotatedBox::Contains(double u, double v) const {
  const Eigen::Vector2d p(u - x, v - y);
  // A pixel on an edge counts as inside despite the rounding of the projections.
  const double slack = 1e-9 * (1.0 + std::abs(w) + std::abs(h));
  return std::abs(p.dot(SideW(theta))) <= w / 2.0 + slack && std::abs(p.dot(SideH(theta))) <= h / 2.0 + slack;
}

double Eq7To10AngleDeg(const Corners& corners) {
  for (int i = 0; i < 4; ++i) {
    GRASPKIT_CHECK_ARG(corners[i].allFinite(), "box corner A", i + 1, " is not finite: (", corners[i].x(),
                       ", ", corners[i].y(), ")");
  }
  const Eigen::Vector2d& a1 = corners[0];
  const Eigen::Vector2d& a2 = corners[1];
  const Eigen::Vector2d& a3 = corners[2];
  const double l1 = (a2 - a1).norm();  // eq 7
  const double l2 = (a3 - a2).norm();  // eq 8
  // Equal up to rounding is a square: corners computed from a square's (w, θ) differ in the last bits.
  const bool l2_longer = l2 > l1 + 1e-12 * (l1 + l2);
  double theta2 = 0.0;
  if (a2.x() == a3.x()) {
    theta2 = l2_longer ? 90.0 : 0.0;  // the limits of eqs 9 and 10 (90° + 90° ≡ 0°)
  } else {
    const double alpha = RadToDeg(std::atan(std::abs((a2.y() - a3.y()) / (a2.x() - a3.x()))));
    theta2 = l2_longer ? alpha : 90.0 + alpha;  // eq 9 : eq 10
  }
  return theta2 >= 180.0 ? theta2 - 180.0 : theta2;
}

double FineAngleDeg(const RotatedBox& box) {
  // w < h: the w side (along θ) is the short one; otherwise (a square too) the h side, 90° on.
  const double deg = RadToDeg(box.theta);
  return WrapHalfTurnDeg(box.w < box.h ? deg : deg + 90.0);
}

double AngleDifferenceMod180Deg(double a_deg, double b_deg) {
  return std::abs(WrapHalfTurnDeg(a_deg - b_deg));
}

AngleFusion FuseAngles(double theta1_deg, double u, double v, const std::optional<RotatedBox>& box,
                       double tolerance_deg) {
  GRASPKIT_CHECK_ARG(std::isfinite(tolerance_deg) && tolerance_deg >= 0.0,
                     "angle fusion tolerance T must be finite and >= 0 degrees, got ", tolerance_deg);
  GRASPKIT_CHECK_ARG(std::isfinite(theta1_deg), "stage-1 angle theta1 is not finite: ", theta1_deg);
  GRASPKIT_CHECK_ARG(std::isfinite(u) && std::isfinite(v), "stage-1 grasp centre is not finite: (", u, ", ",
                     v, ")");
  AngleFusion out;
  out.theta_deg = WrapHalfTurnDeg(theta1_deg);
  if (!box) return out;
  GRASPKIT_CHECK_ARG(box->IsFinite() && box->w >= 0.0 && box->h >= 0.0, "stage-2 box is not finite or has a ",
                     "negative side: x ", box->x, " y ", box->y, " w ", box->w, " h ", box->h, " theta ",
                     box->theta);
  const double theta2 = FineAngleDeg(*box);
  out.difference_deg = AngleDifferenceMod180Deg(theta2, theta1_deg);
  out.centre_inside = box->Contains(u, v);
  // eq 11; the slack absorbs the rounding of degrees → radians → degrees, so that T itself fuses.
  out.fused = out.centre_inside && out.difference_deg <= tolerance_deg + 1e-9;
  if (out.fused) out.theta_deg = theta2;
  return out;
}

Grasp WithAngleDeg(Grasp g, double theta_deg) {
  g.theta = WrapHalfPi(DegToRad(theta_deg));
  return g;
}

}  // namespace graspkit
