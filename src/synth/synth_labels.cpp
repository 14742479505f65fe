// A synthetic scene's labels from its rendered segmentation (synth_labels.h).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "graspkit/core/angles.h"
#include "synth_labels.h"

namespace graspkit::sim::synth_labels {
namespace {

using Eigen::Matrix2d;
using Eigen::Vector2d;

// The run of `label` through p along d: its edges at p + lo·d and p + hi·d, half-way between the
// last sample on the label and the first off it (0.25 px steps). Empty when p is not on the
// label or the run is longer than `max_px` either way.
struct Run {
  double lo = 0, hi = 0;
  double length() const { return hi - lo; }
};
std::optional<Run> RunThrough(const LabelImage& L, int label, const Vector2d& p, const Vector2d& d,
                              double max_px) {
  if (L.At(p) != label) return std::nullopt;
  constexpr double kStep = 0.25;
  Run r;
  for (int sign : {-1, 1}) {
    double s = 0;
    while (L.At(p + (s + sign * kStep) * d) == label) {
      s += sign * kStep;
      if (std::abs(s) > max_px) return std::nullopt;
    }
    (sign < 0 ? r.lo : r.hi) = s + sign * kStep / 2;
  }
  return r;
}

Vector2d Rotate(const Vector2d& d, double a) {
  return {std::cos(a) * d.x() - std::sin(a) * d.y(), std::sin(a) * d.x() + std::cos(a) * d.y()};
}

struct MaskGrasp {
  Vector2d centre;
  Vector2d closing;  // unit, pixels
  double width_px = 0;
};

// The closing direction through p within ±30° of d that gives the narrowest run (an antipodal
// pair across the local section: 5° steps, then 1° steps around the best), and the grasp
// centred on that run.
std::optional<MaskGrasp> NarrowestThrough(const LabelImage& L, int label, Vector2d p, Vector2d d,
                                          double max_px) {
  std::optional<MaskGrasp> best;
  for (const auto& [span_deg, step_deg] : {std::pair{30.0, 5.0}, std::pair{4.0, 1.0}}) {
    const Vector2d d0 = best ? best->closing : d;
    const Vector2d p0 = best ? best->centre : p;
    for (double a = -span_deg; a <= span_deg + 1e-9; a += step_deg) {
      const Vector2d da = Rotate(d0, DegToRad(a));
      const std::optional<Run> r = RunThrough(L, label, p0, da, max_px);
      if (!r) continue;
      if (!best || r->length() < best->width_px - 1e-9) {
        best = MaskGrasp{p0 + (r->lo + r->hi) / 2 * da, da, r->length()};
      }
    }
    if (!best) return std::nullopt;
  }
  return best;
}

// A grasp as its Cornell text gives it back: corners at 0.01 px, then Grasp::FromCorners. What
// is executed is exactly what is written.
std::string CornersText(const Grasp& g) {
  std::string out;
  char line[64];
  for (const Eigen::Vector2d& c : g.ToCorners()) {
    std::snprintf(line, sizeof line, "%.2f %.2f\n", c.x(), c.y());
    out += line;
  }
  return out;
}
Grasp AsWritten(const Grasp& g) {
  Corners c;
  const std::string text = CornersText(g);
  std::sscanf(text.c_str(), "%lf %lf %lf %lf %lf %lf %lf %lf", &c[0].x(), &c[0].y(), &c[1].x(), &c[1].y(),
              &c[2].x(), &c[2].y(), &c[3].x(), &c[3].y());
  return Grasp::FromCorners(c);
}

}  // namespace

// The box, and up to M antipodal grasps across the object's mask: centres on runs across its
// principal axis at evenly spread positions, each turned to the narrowest local section.
ObjectLabels LabelObject(const SynthParams& p, const SceneParams& cell, double max_opening_m,
                         const LabelImage& L, int k, const std::string& name) {
  ObjectLabels out;
  out.object.label = k + 1;
  out.object.name = name;
  const RenderedFrame& f = L.frame();
  std::vector<cv::Point> pts;
  for (int v = 0; v < f.height; ++v) {
    for (int u = 0; u < f.width; ++u) {
      if (f.segmentation[static_cast<size_t>(v) * f.width + u] == k + 1) pts.emplace_back(u, v);
    }
  }
  out.object.area_px = static_cast<long>(pts.size());
  if (pts.size() < 3) return out;
  const cv::RotatedRect rr = cv::minAreaRect(pts);
  cv::Point2f c[4];
  rr.points(c);
  const Vector2d e01(c[1].x - c[0].x, c[1].y - c[0].y), e12(c[2].x - c[1].x, c[2].y - c[1].y);
  const bool first_long = e01.norm() >= e12.norm();
  const Vector2d along = first_long ? e01 : e12;
  out.object.box = {rr.center.x, rr.center.y, along.norm(), (first_long ? e12 : e01).norm(),
                    WrapHalfPi(std::atan2(-along.y(), along.x()))};
  if (pts.size() < 30) return out;  // too small a view to grasp from

  // Principal axis of the mask.
  Vector2d mean = Vector2d::Zero();
  for (const cv::Point& q : pts) mean += Vector2d(q.x, q.y);
  mean /= static_cast<double>(pts.size());
  Matrix2d cov = Matrix2d::Zero();
  for (const cv::Point& q : pts) {
    const Vector2d d = Vector2d(q.x, q.y) - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Matrix2d> eig(cov);
  Vector2d axis = eig.eigenvectors().col(1);                          // the larger eigenvalue
  if (axis.x() < 0 || (axis.x() == 0 && axis.y() < 0)) axis = -axis;  // a fixed sign
  const Vector2d across(-axis.y(), axis.x());
  double t_lo = 1e9, t_hi = -1e9, s_lo = 1e9, s_hi = -1e9;
  for (const cv::Point& q : pts) {
    const Vector2d d = Vector2d(q.x, q.y) - mean;
    t_lo = std::min(t_lo, d.dot(axis));
    t_hi = std::max(t_hi, d.dot(axis));
    s_lo = std::min(s_lo, d.dot(across));
    s_hi = std::max(s_hi, d.dot(across));
  }

  const CameraIntrinsics& K = cell.camera;
  const double max_px = 2.0 * max_opening_m * K.fx / 0.3;  // generous: nearer than 0.3 m
  std::vector<MaskGrasp> found;
  const int positions = std::max(8, 3 * p.max_candidates);
  for (int j = 0; j < positions; ++j) {
    const double t = t_lo + (j + 0.5) / positions * (t_hi - t_lo);
    // The runs of the mask across the axis at t (two for the open jaws of a wrench, say).
    bool on = false;
    double run_start = 0;
    for (double s = s_lo - 2; s <= s_hi + 2.5; s += 0.5) {
      const bool here = L.At(mean + t * axis + s * across) == k + 1;
      if (here && !on) run_start = s;
      if (!here && on) {
        const Vector2d seed = mean + t * axis + (run_start + s - 0.5) / 2 * across;
        if (std::optional<MaskGrasp> g = NarrowestThrough(L, k + 1, seed, across, max_px))
          found.push_back(*g);
      }
      on = here;
    }
  }

  // Metric checks, and no two grasps at the same place and angle.
  std::vector<std::pair<Grasp, double>> kept;
  for (const MaskGrasp& m : found) {
    if (L.At(m.centre) != k + 1) continue;
    const long u = std::lround(m.centre.x()), v = std::lround(m.centre.y());
    const double z = f.depth_m[static_cast<size_t>(v) * f.width + u];
    if (!std::isfinite(z) || z <= 0.05 || z >= 5.0) continue;
    const double px_per_m = K.fx / z;
    const double width_m = m.width_px / px_per_m;
    if (width_m < p.min_width_m || width_m + p.opening_margin_m > max_opening_m) continue;
    Grasp g;
    g.x = m.centre.x();
    g.y = m.centre.y();
    g.theta = WrapHalfPi(std::atan2(-m.closing.y(), m.closing.x()));
    g.w = m.width_px + p.opening_margin_m * px_per_m;
    g.h = cell.gripper.jaw_m * px_per_m;
    const bool repeat = std::any_of(kept.begin(), kept.end(), [&](const auto& o) {
      return std::hypot(o.first.x - g.x, o.first.y - g.y) < 0.5 * g.h &&
             GraspAngleDistance(o.first.theta, g.theta) < DegToRad(15.0);
    });
    if (!repeat) kept.emplace_back(g, width_m);
  }
  // M of them, evenly spread along the object.
  const int n = static_cast<int>(kept.size());
  const int m = std::min(n, p.max_candidates);
  for (int i = 0; i < m; ++i) {
    const auto& [g, width_m] = kept[static_cast<size_t>((i + 0.5) * n / m)];
    out.grasps.emplace_back(AsWritten(g), width_m);
  }
  return out;
}

std::string LabelText(const std::vector<Grasp>& grasps) {
  std::string out;
  for (const Grasp& g : grasps) out += CornersText(g);
  return out;
}

}  // namespace graspkit::sim::synth_labels
