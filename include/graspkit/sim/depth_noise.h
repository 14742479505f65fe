#pragma once
/// @file
/// A structured-light depth camera's errors on a rendered frame (issue 28 item 2, `--depth-noise`):
/// axial noise growing with range, holes at depth edges, and disparity quantisation. Parameters of
/// the Kinect v1 class of sensor (a projector 7.5 cm beside the camera, 1/8-pixel sub-disparity):
/// - axial noise σ_z(z) = 0.0012 + 0.0019 (z − 0.4)² m (Nguyen, Izadi, Lovell, "Modeling Kinect
///   sensor noise for improved 3D reconstruction and tracking", 3DIMPVT 2012, eq 4, 10° < θ < 60°);
/// - quantisation in disparity d = f·b/z, d rounded to 1/8 px (Khoshelham & Elberink, "Accuracy and
///   resolution of Kinect depth data", Sensors 2012, §2.3): a step of z²/(8 f b), 1.4 mm at 0.7 m;
/// - holes where the projector's pattern is occluded or smeared: a pixel within one pixel of a
///   jump of more than 1 cm is lost with probability 1/2 (after Nguyen et al.'s and Khoshelham's
///   observation that edges lose 1-2 px; the probability is this project's choice).
/// Deterministic: the same frame, parameters and seed give the same bytes. No OpenCV.

#include <cstdint>

#include "graspkit/sim/renderer.h"

namespace graspkit::sim {

struct DepthNoiseParams {
  double sigma0_m = 0.0012;    ///< Axial σ at z_ref. @pre ≥ 0.
  double sigma2_m = 0.0019;    ///< Growth of σ with (z − z_ref)², m/m². @pre ≥ 0.
  double z_ref_m = 0.4;        ///< @pre ≥ 0.
  double baseline_m = 0.075;   ///< Projector-camera baseline. @pre > 0.
  double subpixel = 0.125;     ///< Disparity step, pixels; 0: no quantisation. @pre ≥ 0.
  double edge_jump_m = 0.01;   ///< A neighbour this much nearer or farther makes an edge. @pre > 0.
  int edge_radius_px = 1;      ///< Pixels either side of an edge that may be lost. @pre in [0, 5].
  double edge_dropout = 0.5;   ///< Probability a pixel near an edge is lost (depth 0). @pre in [0, 1].

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Adds the sensor's errors to `frame.depth_m` in place (RGB and labels untouched). Pixels at or
/// beyond `far_m` (nothing drawn) stay as they are. `focal_px` is the camera's fx.
/// @throws std::invalid_argument as DepthNoiseParams::Validate, or for a frame whose depth does
///   not have width × height pixels.
void ApplyDepthNoise(RenderedFrame& frame, double focal_px, const DepthNoiseParams& params, std::uint32_t seed,
                     std::uint32_t stream, double far_m = 5.0);

}  // namespace graspkit::sim
