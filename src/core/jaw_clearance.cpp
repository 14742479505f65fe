#include "graspkit/core/jaw_clearance.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "graspkit/core/error.h"
#include "graspkit/core/grasp.h"

namespace graspkit {
namespace {

bool NonNegative(double v) { return std::isfinite(v) && v >= 0; }
bool Positive(double v) { return std::isfinite(v) && v > 0; }

// A rectangle in the gripper's plane at the centre depth: s along x_G (closing), t along y_G
// (the jaw), both metres from the grasp centre.
struct Region {
  double s_lo, s_hi, t_half;
};

struct RegionScan {
  int valid = 0;
  int above = 0;  // valid pixels nearer than the threshold
  double nearest_m = std::numeric_limits<double>::infinity();
  int nearest_u = -1, nearest_v = -1;
};

}  // namespace

void JawClearanceParams::Validate() const {
  GRASPKIT_CHECK_ARG(Positive(max_opening_m), "jaw check: max opening must be > 0 m, got ", max_opening_m);
  GRASPKIT_CHECK_ARG(NonNegative(opening_margin_m), "jaw check: opening margin must be >= 0 m, got ",
                     opening_margin_m);
  GRASPKIT_CHECK_ARG(Positive(jaw_width_m), "jaw check: jaw width must be > 0 m, got ", jaw_width_m);
  GRASPKIT_CHECK_ARG(Positive(finger_thickness_m), "jaw check: finger thickness must be > 0 m, got ",
                     finger_thickness_m);
  GRASPKIT_CHECK_ARG(NonNegative(grasp_depth_m), "jaw check: grasp depth must be >= 0 m, got ", grasp_depth_m);
  GRASPKIT_CHECK_ARG(NonNegative(tcp_to_fingertip_m), "jaw check: TCP to fingertip must be >= 0 m, got ",
                     tcp_to_fingertip_m);
  GRASPKIT_CHECK_ARG(!std::isnan(max_fingertip_depth_m) && max_fingertip_depth_m > 0,
                     "jaw check: max fingertip depth must be > 0 m (inf: none), got ", max_fingertip_depth_m);
  GRASPKIT_CHECK_ARG(NonNegative(clearance_m), "jaw check: clearance must be >= 0 m, got ", clearance_m);
  GRASPKIT_CHECK_ARG(std::isfinite(min_between_fraction) && min_between_fraction > 0 && min_between_fraction <= 1,
                     "jaw check: min between fraction must be in (0, 1], got ", min_between_fraction);
  GRASPKIT_CHECK_ARG(NonNegative(min_valid_depth_m), "jaw check: min valid depth must be >= 0 m, got ",
                     min_valid_depth_m);
}

const char* ToString(JawFootprint footprint) {
  switch (footprint) {
    case JawFootprint::kFree:
      return "free";
    case JawFootprint::kBlocked:
      return "blocked";
    case JawFootprint::kUnknown:
      return "unknown";
  }
  return "unknown";
}

JawClearance CheckJawClearance(const Grasp& grasp, const DepthImageView& depth, const CameraIntrinsics& K,
                               const JawClearanceParams& params) {
  GRASPKIT_CHECK_ARG(grasp.IsFinite(), "jaw check: grasp is not finite: ", ToString(grasp));
  GRASPKIT_CHECK_ARG(grasp.w > 0 && grasp.h > 0, "jaw check: grasp width and height must be > 0, got w=", grasp.w,
                     " h=", grasp.h);
  K.Validate();
  params.Validate();
  GRASPKIT_CHECK_ARG(depth.data != nullptr && depth.width == K.width && depth.height == K.height,
                     "jaw check: depth image is ", depth.width, "x", depth.height, " but the intrinsics say ",
                     K.width, "x", K.height);
  JawClearance out;
  const double u0 = grasp.x, v0 = grasp.y;
  if (u0 < 0 || v0 < 0 || u0 > K.width - 1 || v0 > K.height - 1) {
    out.reason = "the grasp centre lies outside the image";
    return out;
  }
  DepthWindowParams window;
  window.min_depth_m = params.min_valid_depth_m;
  window.max_depth_m = std::max(10.0, 2 * params.min_valid_depth_m + 1);
  const DepthReading zc = RobustDepthAt(depth, u0, v0, window);
  if (!zc) {
    out.reason = "no valid depth at the grasp centre";
    return out;
  }
  const double z = *zc.depth_m;
  out.centre_depth_m = z;
  // Closing axis x_G in C is (cos θ, −sin θ, 0), the jaw axis y_G = (sin θ, cos θ, 0) (R_CG = Rz(−θ)).
  const double c = std::cos(grasp.theta), s = std::sin(grasp.theta);
  const double opening_m = grasp.w * z * std::hypot(c / K.fx, s / K.fy);
  out.fits = opening_m <= params.max_opening_m;
  out.open_m = std::min(params.max_opening_m, opening_m + params.opening_margin_m);
  out.fingertip_depth_m =
      std::min(z + params.grasp_depth_m + params.tcp_to_fingertip_m, params.max_fingertip_depth_m);
  const double threshold = out.fingertip_depth_m - params.clearance_m;

  const auto scan = [&](const Region& r) {
    RegionScan sc;
    // The region's pixel bounding box (the corners' metric offsets mapped at depth z).
    double umin = 1e18, umax = -1e18, vmin = 1e18, vmax = -1e18;
    for (double sa : {r.s_lo, r.s_hi}) {
      for (double ta : {-r.t_half, r.t_half}) {
        const double xm = sa * c + ta * s, ym = -sa * s + ta * c;
        const double u = u0 + K.fx * xm / z, v = v0 + K.fy * ym / z;
        umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
      }
    }
    const int ua = std::max(0, static_cast<int>(std::floor(umin))), ub = std::min(K.width - 1, static_cast<int>(std::ceil(umax)));
    const int va = std::max(0, static_cast<int>(std::floor(vmin))), vb = std::min(K.height - 1, static_cast<int>(std::ceil(vmax)));
    for (int v = va; v <= vb; ++v) {
      for (int u = ua; u <= ub; ++u) {
        const double xm = (u - u0) * z / K.fx, ym = (v - v0) * z / K.fy;
        const double sp = xm * c - ym * s, tp = xm * s + ym * c;
        if (sp < r.s_lo || sp > r.s_hi || std::abs(tp) > r.t_half) continue;
        const double d = depth.at(u, v);
        if (!std::isfinite(d) || d <= params.min_valid_depth_m) continue;
        ++sc.valid;
        if (d < threshold) ++sc.above;
        if (d < sc.nearest_m) sc.nearest_m = d, sc.nearest_u = u, sc.nearest_v = v;
      }
    }
    return sc;
  };

  const double half_open = out.open_m / 2, t_half = params.jaw_width_m / 2;
  const char* side_name[2] = {"-x", "+x"};
  std::ostringstream why;
  for (int k = 0; k < 2; ++k) {
    const double sign = k == 0 ? -1.0 : 1.0;
    const double a = sign * half_open, b = sign * (half_open + params.finger_thickness_m);
    const RegionScan sc = scan({std::min(a, b), std::max(a, b), t_half});
    if (sc.valid == 0) {
      out.jaw[k] = JawFootprint::kUnknown;
      if (why.tellp() == 0) why << "no valid depth under the " << side_name[k] << " jaw";
    } else if (sc.above > 0) {
      out.jaw[k] = JawFootprint::kBlocked;
      if (why.tellp() == 0) {
        why << "the " << side_name[k] << " jaw lands on something "
            << std::lround(1000 * (out.fingertip_depth_m - sc.nearest_m)) << " mm above the fingertips at pixel ("
            << sc.nearest_u << ", " << sc.nearest_v << ")";
      }
    } else {
      out.jaw[k] = JawFootprint::kFree;
    }
  }
  const RegionScan between = scan({-half_open, half_open, t_half});
  out.object_between = between.valid > 0 && between.above >= params.min_between_fraction * between.valid;
  if (why.tellp() == 0 && !out.object_between) {
    why << "nothing between the jaws stands above the fingertips (" << between.above << " of " << between.valid
        << " pixels): they close on air";
  }
  if (!out.fits) {
    std::ostringstream wide;
    wide << "the grasp's opening " << std::lround(1000 * opening_m) << " mm is wider than the gripper's "
         << std::lround(1000 * params.max_opening_m) << " mm";
    out.reason = wide.str();
  } else {
    out.reason = why.str();
  }
  return out;
}

}  // namespace graspkit
