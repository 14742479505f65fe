#include "graspkit/core/grasp.h"

#include <cmath>
#include <cstdio>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"

namespace graspkit {

bool Grasp::IsFinite() const {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(w) && std::isfinite(h) &&
         std::isfinite(theta);
}

Eigen::Vector2d Grasp::OpeningDirection() const {
  // CCW on screen with y down: the pixel-space direction is (cos θ, −sin θ).
  return {std::cos(theta), -std::sin(theta)};
}

Corners Grasp::ToCorners() const {
  const Eigen::Vector2d c(x, y);
  const Eigen::Vector2d d = OpeningDirection() * (w / 2.0);
  // Jaw direction: the opening direction turned +90° in pixel space.
  const Eigen::Vector2d j = Eigen::Vector2d(-OpeningDirection().y(), OpeningDirection().x()) * (h / 2.0);
  return {c - d - j, c + d - j, c + d + j, c - d + j};
}

Grasp Grasp::FromCorners(const Corners& c) {
  for (int i = 0; i < 4; ++i) {
    GRASPKIT_CHECK_ARG(c[i].allFinite(), "grasp corner ", i, " is not finite: (", c[i].x(), ", ",
                       c[i].y(), ")");
  }
  Grasp g;
  const Eigen::Vector2d centre = (c[0] + c[1] + c[2] + c[3]) / 4.0;
  g.x = centre.x();
  g.y = centre.y();
  g.w = ((c[1] - c[0]).norm() + (c[2] - c[3]).norm()) / 2.0;
  g.h = ((c[2] - c[1]).norm() + (c[3] - c[0]).norm()) / 2.0;
  const Eigen::Vector2d e = c[1] - c[0];
  g.theta = WrapHalfPi(std::atan2(-e.y(), e.x()));
  return g;
}

std::string ToString(const Grasp& g) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.2f %.2f %.2f %.2f %.2f", g.x, g.y, g.w, g.h, RadToDeg(g.theta));
  return buf;
}

}  // namespace graspkit
