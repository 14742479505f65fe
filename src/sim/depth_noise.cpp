// A structured-light sensor's depth errors on a rendered frame (depth_noise.h).
#include "graspkit/sim/depth_noise.h"

#include <cmath>
#include <random>
#include <vector>

#include "graspkit/core/error.h"

namespace graspkit::sim {
namespace {

// Doubles from mt19937's output, which the standard fixes bit for bit.
double Uniform01(std::mt19937& g) { return (static_cast<double>(g()) + 0.5) / 4294967296.0; }

// A standard normal by Box-Muller on our own uniforms (std::normal_distribution is not portable).
double Normal(std::mt19937& g) {
  const double u1 = Uniform01(g), u2 = Uniform01(g);
  return std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace

void DepthNoiseParams::Validate() const {
  GRASPKIT_CHECK_ARG(std::isfinite(sigma0_m) && sigma0_m >= 0, "depth noise sigma0 must be >= 0 m, got ", sigma0_m);
  GRASPKIT_CHECK_ARG(std::isfinite(sigma2_m) && sigma2_m >= 0, "depth noise sigma2 must be >= 0, got ", sigma2_m);
  GRASPKIT_CHECK_ARG(std::isfinite(z_ref_m) && z_ref_m >= 0, "depth noise z_ref must be >= 0 m, got ", z_ref_m);
  GRASPKIT_CHECK_ARG(std::isfinite(baseline_m) && baseline_m > 0, "baseline must be > 0 m, got ", baseline_m);
  GRASPKIT_CHECK_ARG(std::isfinite(subpixel) && subpixel >= 0, "disparity step must be >= 0 px, got ", subpixel);
  GRASPKIT_CHECK_ARG(std::isfinite(edge_jump_m) && edge_jump_m > 0, "edge jump must be > 0 m, got ", edge_jump_m);
  GRASPKIT_CHECK_ARG(edge_radius_px >= 0 && edge_radius_px <= 5, "edge radius must be in [0, 5] px, got ",
                     edge_radius_px);
  GRASPKIT_CHECK_ARG(std::isfinite(edge_dropout) && edge_dropout >= 0 && edge_dropout <= 1,
                     "edge dropout must be in [0, 1], got ", edge_dropout);
}

void ApplyDepthNoise(RenderedFrame& frame, double focal_px, const DepthNoiseParams& p, std::uint32_t seed,
                     std::uint32_t stream, double far_m) {
  p.Validate();
  const int w = frame.width, h = frame.height;
  GRASPKIT_CHECK_ARG(w > 0 && h > 0 && frame.depth_m.size() == static_cast<size_t>(w) * h,
                     "depth noise needs a frame of width x height depths, got ", frame.depth_m.size(), " for ", w,
                     " x ", h);
  GRASPKIT_CHECK_ARG(std::isfinite(focal_px) && focal_px > 0, "focal length must be > 0 px, got ", focal_px);
  std::seed_seq seq{seed, stream, 0x444e4f49u /* "DNOI" */};
  std::mt19937 g(seq);
  const std::vector<float> clean = frame.depth_m;
  const auto drawn = [&](float z) { return std::isfinite(z) && z > 0 && z < far_m; };
  // Edges on the clean depth: a 4-neighbour more than edge_jump_m away.
  std::vector<std::uint8_t> edge(clean.size(), 0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float z = clean[v * w + u];
      const bool jump = (u + 1 < w && std::abs(clean[v * w + u + 1] - z) > p.edge_jump_m) ||
                        (v + 1 < h && std::abs(clean[(v + 1) * w + u] - z) > p.edge_jump_m);
      if (!jump) continue;
      for (int dv = -p.edge_radius_px; dv <= p.edge_radius_px + 1; ++dv) {
        for (int du = -p.edge_radius_px; du <= p.edge_radius_px + 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu >= 0 && uu < w && vv >= 0 && vv < h) edge[vv * w + uu] = 1;
        }
      }
    }
  }
  const double fb = focal_px * p.baseline_m;
  for (size_t i = 0; i < clean.size(); ++i) {
    const float z0 = clean[i];
    // Every pixel draws the same count, so one pixel's fate never shifts another's.
    const double n = Normal(g), drop = Uniform01(g);
    if (!drawn(z0)) continue;
    if (edge[i] && drop < p.edge_dropout) {
      frame.depth_m[i] = 0.0f;
      continue;
    }
    const double dz = z0 - p.z_ref_m;
    double z = z0 + (p.sigma0_m + p.sigma2_m * dz * dz) * n;
    if (p.subpixel > 0 && z > 0) {
      const double d = std::round(fb / z / p.subpixel) * p.subpixel;
      z = d > 0 ? fb / d : 0.0;
    }
    frame.depth_m[i] = static_cast<float>(std::max(z, 0.0));
  }
}

}  // namespace graspkit::sim
