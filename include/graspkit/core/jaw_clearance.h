#pragma once
/// @file
/// Whether a top-down parallel-jaw grasp has room for its jaws, from the depth image alone: the
/// check GPD makes of the hand against the point cloud (ten Pas, Gualtieri, Saenko, Platt, "Grasp
/// Pose Detection in Point Clouds", IJRR 2017, §4: no cloud point inside the hand's finger
/// volumes, some between them), cut down to the two jaws' landing footprints and the closing
/// region, seen from the camera.
///
/// The gripper descends along the optical axis +z_C (as GraspToBase plans it), open to
/// min(max opening, opening + margin), until the pad centres are `grasp_depth_m` beyond the seen
/// surface at the grasp centre; its fingertips then reach `tcp_to_fingertip_m` further. A jaw
/// collides when something in its footprint stands above the fingertips (by more than the
/// clearance); the grasp closes on air when nothing between the jaws does.
///
/// Pinhole geometry at the centre's depth; lens distortion is ignored (a footprint is a few
/// pixels off at worst). Eigen-only core; no printing.

#include <limits>
#include <string>

#include "graspkit/core/camera.h"
#include "graspkit/core/grasp.h"

namespace graspkit {

/// The gripper and how it is driven, as far as the check needs it. All metres.
struct JawClearanceParams {
  double max_opening_m = 0.085;      ///< Pad-to-pad distance fully open. @pre > 0.
  double opening_margin_m = 0.03;    ///< Added to the grasp's opening on the way down. @pre ≥ 0.
  double jaw_width_m = 0.022;        ///< Pad extent along the jaw (across the closing axis). @pre > 0.
  double finger_thickness_m = 0.008; ///< Finger extent along the closing axis, outward from the pad face. @pre > 0.
  double grasp_depth_m = 0.015;      ///< Pad centres this far beyond the seen surface. @pre ≥ 0.
  double tcp_to_fingertip_m = 0.019; ///< Fingertips this far beyond the pad centres. @pre ≥ 0.
  /// The fingertips go no deeper than this camera depth (the trial keeps them above the table);
  /// ∞: no floor. @pre > 0.
  double max_fingertip_depth_m = std::numeric_limits<double>::infinity();
  /// A pixel blocks a jaw when it is nearer than the fingertips' depth less this. @pre ≥ 0.
  double clearance_m = 0.005;
  /// Between the jaws, at least this fraction of the valid pixels must stand above the fingertips'
  /// depth less the clearance, or the jaws close on air. @pre in (0, 1].
  double min_between_fraction = 0.1;
  /// Depths at or below this are missing (0 is a hole). @pre ≥ 0.
  double min_valid_depth_m = 0.05;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// What lies under one jaw's footprint.
enum class JawFootprint {
  kFree,     ///< Every valid pixel is deeper than the fingertips less the clearance.
  kBlocked,  ///< A valid pixel stands above that: the jaw lands on it.
  kUnknown,  ///< No valid pixel (a hole, or outside the image): counts as not free.
};
/// "free", "blocked", "unknown".
const char* ToString(JawFootprint footprint);

/// The verdict on one grasp. Jaw 0 sits at −x_G (against the grasp's opening direction
/// (cos θ, −sin θ) in the image), jaw 1 at +x_G.
struct JawClearance {
  JawFootprint jaw[2] = {JawFootprint::kUnknown, JawFootprint::kUnknown};
  bool object_between = false;  ///< Something stands between the jaws above the fingertips.
  bool fits = false;            ///< The grasp's opening is within the gripper's.
  double centre_depth_m = 0.0;     ///< The robust depth at the grasp centre (0: none).
  double fingertip_depth_m = 0.0;  ///< Where the fingertips end up, camera depth.
  double open_m = 0.0;             ///< Pad-to-pad distance on the way down.
  /// Empty when clear; otherwise the first reason it is not, one line ("the +x jaw lands on
  /// something 31 mm above the fingertips at pixel (312, 240)", "nothing between the jaws: they
  /// close on air", ...).
  std::string reason;

  bool clear() const {
    return fits && object_between && jaw[0] == JawFootprint::kFree && jaw[1] == JawFootprint::kFree;
  }
  explicit operator bool() const { return clear(); }
};

/// Checks `grasp` against `depth`. Missing depth (≤ min_valid_depth_m, NaN, ∞) is ignored pixel
/// by pixel; a footprint with no valid pixel is kUnknown, and no valid depth at the centre
/// (RobustDepthAt's 7 × 7 median) leaves everything unknown. Footprints and the between region
/// are clipped to the image; what falls outside counts as missing.
/// @throws std::invalid_argument for a grasp that is not finite or w, h not > 0, bad intrinsics,
///   a depth image of another size than the intrinsics, or bad parameters.
JawClearance CheckJawClearance(const Grasp& grasp, const DepthImageView& depth, const CameraIntrinsics& K,
                               const JawClearanceParams& params);

}  // namespace graspkit
