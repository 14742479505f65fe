#pragma once
/// @file
/// Why a top-1 grasp misses the rectangle metric (rectangle_metric.h): one class per image, from
/// the geometry of the top-1 rectangle and the image's ground truth alone (docs/detector.md,
/// "What the misses are made of").
///
/// The classes are mutually exclusive; ClassifyMiss tries them in this order and the first that
/// applies wins. With J the Jaccard threshold, "close" ground truth is a rectangle i whose centre
/// is within `place_fraction · w_i` of the top-1's centre:
///  1. `no_grasp`: there is no top-1 grasp (or it is not finite).
///  2. `hit`: the top-1 is correct (BestMatchingIoU > J): not a miss.
///  3. `wrong_place`: no ground-truth rectangle is close.
///  4. `angle_bin`: some close rectangle i would be matched (IoU > J) by the top-1 turned to θ_i,
///     its centre and size kept: place and size are right, the angle is what fails (either beyond
///     the 30° limit, or within it but enough to spoil the overlap).
///  5. `too_big_w`, `too_small_w`, `too_big_h`, `too_small_h`: some close rectangle i within the
///     angle limit would be matched by the top-1 given i's w and h, its centre and angle kept:
///     the size is what fails. Of w and h the one with the larger |log(top-1 / ground truth)|
///     names the class (w on a tie).
///  6. `other`: close, but neither the angle alone nor the size alone explains the miss (a centre
///     off along the jaw, or angle and size both wrong).

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "graspkit/core/grasp.h"

namespace graspkit {

/// The class of one image's top-1 grasp (see the file comment for the order of tests).
enum class MissClass {
  kHit,
  kNoGrasp,
  kWrongPlace,
  kAngleBin,
  kTooBigW,
  kTooSmallW,
  kTooBigH,
  kTooSmallH,
  kOther
};

/// Every class, in the order of tables.
inline constexpr std::array<MissClass, 9> kMissClasses{
    MissClass::kHit,      MissClass::kNoGrasp,   MissClass::kWrongPlace,
    MissClass::kAngleBin, MissClass::kTooBigW,   MissClass::kTooSmallW,
    MissClass::kTooBigH,  MissClass::kTooSmallH, MissClass::kOther};

/// "hit", "no_grasp", "wrong_place", "angle_bin", "too_big_w", "too_small_w", "too_big_h",
/// "too_small_h", "other".
std::string ToString(MissClass miss);

/// The inverse of ToString.
/// @throws std::invalid_argument naming `text` when it is none of the names.
MissClass ParseMissClass(const std::string& text);

/// What ClassifyMiss compares with.
struct MissParams {
  double jaccard_threshold = 0.25;  ///< J of the metric the image misses. @pre 0 ≤ J < 1.
  double max_angle_deg = 30.0;      ///< The metric's angle limit. @pre in (0, 90].
  /// A ground-truth rectangle i is close when the top-1's centre is within this fraction of its
  /// opening w_i. @pre > 0.
  double place_fraction = 0.5;
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// One image's class and what it was measured against.
struct MissAnalysis {
  MissClass miss = MissClass::kNoGrasp;
  /// Index into the ground truth of the rectangle the class refers to; -1 when there is no finite
  /// rectangle. `hit`: the best-matching one (largest IoU within the angle limit); `no_grasp`: the
  /// first finite one; `wrong_place`: the one with the nearest centre; `angle_bin` and the size
  /// classes: the one the corrected top-1 matches best; `other`: the close one with the largest
  /// IoU within the angle limit, or the nearest close one when that IoU is 0 for all.
  int reference = -1;
  double iou = 0.0;  ///< BestMatchingIoU of the top-1 (0 without one).
  /// Distance between the top-1's centre and the reference's, pixels; NaN without either.
  double centre_distance_px = std::numeric_limits<double>::quiet_NaN();
  /// |θ − θ_ref| modulo 180°, degrees in [0, 90]; NaN without either.
  double angle_error_deg = std::numeric_limits<double>::quiet_NaN();
  /// top-1's w / reference's w and h / reference's h; NaN without either (inf for a zero side).
  double w_ratio = std::numeric_limits<double>::quiet_NaN();
  double h_ratio = std::numeric_limits<double>::quiet_NaN();
};

/// Classifies one image's top-1 grasp (nullptr: the detector gave none) against its ground truth.
/// Non-finite ground-truth rectangles are ignored.
/// @throws std::invalid_argument for bad params (MissParams::Validate).
MissAnalysis ClassifyMiss(const Grasp* top1, const std::vector<Grasp>& ground_truth,
                          const MissParams& params = {});

}  // namespace graspkit
