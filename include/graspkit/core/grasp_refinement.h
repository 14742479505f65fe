#pragma once
/// @file
/// Refining a grasp on its object's mask (issue 12, past the paper): the closing direction from
/// the mask's second moments, and the centre moved to the middle of the object's chord along the
/// opening. In the simulated cell a jaw that meets the object at one end of its pad twists it
/// (about 0.35 N·m of platform Z torque at 2° of error), and a centre off the chord's middle lets
/// one jaw touch first and push.

#include <functional>
#include <optional>

#include "graspkit/core/grasp.h"

namespace graspkit {

/// Zeroth to second moments of a set of pixels (an object's mask), accumulated one pixel at a time.
struct PixelMoments {
  double n = 0, su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
  void Add(double u, double v) {
    n += 1;
    su += u;
    sv += v;
    suu += u * u;
    svv += v * v;
    suv += u * v;
  }
  /// The direction across the pixels' principal (long) axis, radians in Grasp's convention
  /// ([−π/2, π/2), counter-clockwise on screen): the direction a two-finger gripper closes along.
  /// None for fewer than `min_pixels` pixels, or when the spread along the long axis is less than
  /// `min_elongation` times the spread across it (a round blob has no axis).
  /// @pre min_elongation ≥ 1.
  std::optional<double> ClosingAngle(double min_pixels = 20, double min_elongation = 1.5) const;
};

/// The grasp moved along its opening direction so that its centre is the middle of the object's
/// chord through it. From the centre, `on_object(u, v)` is followed in half-pixel steps both ways
/// along the opening, each way at most `max_reach_w` × w; the centre moves by half the difference
/// of the two reaches. Width, jaw size, angle and score are kept. A grasp that is not finite, has
/// no width, or whose centre is not on the object comes back unchanged, and so does one whose
/// chord is longer than the reach both ways (the object is wider than the grasp looks).
/// @pre max_reach_w > 0.
/// @throws std::invalid_argument for a bad reach.
Grasp CentreOnChord(const Grasp& g, const std::function<bool(double u, double v)>& on_object,
                    double max_reach_w = 1.0);

/// What RefineOnMask did.
struct MaskRefinement {
  Grasp grasp;                           ///< The refined grasp.
  std::optional<double> theta3_deg;      ///< The mask's closing direction (none: no axis), degrees.
  bool angle_replaced = false;           ///< Whether θ3 replaced the grasp's angle.
};

/// The one refinement rule: θ3 = `moments`' closing direction replaces the grasp's angle when the
/// two agree within `tolerance_deg` modulo 180° (eq 11's test, with the mask in place of the
/// rotated box), then the grasp is centred on the object's chord (CentreOnChord).
/// @pre tolerance_deg ≥ 0. @throws std::invalid_argument for a bad tolerance.
MaskRefinement RefineOnMask(const Grasp& g, const PixelMoments& moments,
                            const std::function<bool(double u, double v)>& on_object, double tolerance_deg);

}  // namespace graspkit
