#pragma once
/// @file
/// Grasp-and-lift trials (SPEC §8, Table 2, in simulation): each object, free on the platform,
/// at seeded random placements; the grasp comes from a GraspSource (the oracle now, the
/// detector later); success = lifted ≥ 5 cm and held for 1 s.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "graspkit/core/grasp.h"
#include "graspkit/sim/grasp_source.h"
#include "graspkit/sim/grasp_trial.h"
#include "graspkit/sim/scene.h"

namespace graspkit::sim {

/// Settings of a series of trials.
struct TrialsParams {
  std::vector<std::string> objects{"pliers", "shampoo", "mouse", "glasses_case", "glue_stick", "screwdriver"};
  int placements = 10;                   ///< Random placements an object. @pre ≥ 1.
  std::uint32_t seed = 1;                ///< Placement k of object "name" depends on (seed, name, k) only.
  double placement_half_range_m = 0.08;  ///< x, y uniform in ±this on the platform. @pre ≥ 0.
  double settle_s = 0.3;                 ///< The object settles this long before the grasp. @pre ≥ 0.
  /// Objects per scene. 1: the object alone. K > 1: the object under test and the K − 1 objects
  /// that follow it in `objects` (cyclically) on a 3-wide grid 15 cm × 12 cm apart, each jittered
  /// by ±2 cm with a random yaw, drawn again until its footprint keeps layout.h's gap
  /// (kDefaultObjectGap_m) to those placed before it; they are grasped in that order, and each grasped object is
  /// removed before the next (the scene is rebuilt with the remaining objects at their
  /// placements), so a placement gives K trials. @pre 1 ≤ K ≤ 6.
  int clutter = 1;
  SceneParams scene;                     ///< The cell; its `objects` are replaced by the free objects.
  GraspTrialParams trial;                ///< `lift` is forced on.

  /// @throws std::invalid_argument naming the first bad field or unknown object.
  void Validate() const;
};

/// One grasp of one placement by one variant of the source.
struct TrialRecord {
  std::string object;
  int placement = 0;
  std::string variant;
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;  ///< The placement (platform frame P).
  bool has_grasp = false;                      ///< Whether the source gave a grasp.
  Grasp grasp;                                 ///< The image grasp that was executed.
  TrialOutcome outcome = TrialOutcome::kMissed;
  std::string message;
  double lift_m = 0.0;
  double peak_abs_mz_nm = 0.0;  ///< Platform Z torque from the start of closing.
  double mean_abs_mz_nm = 0.0;
  double sim_time_s = 0.0, wall_time_s = 0.0;
};

/// Successes out of trials.
struct Tally {
  int trials = 0;
  int success = 0;
  double rate() const { return trials ? static_cast<double>(success) / trials : 0.0; }
};

/// One variant's trials in numbers.
struct VariantSummary {
  Tally tally;
  /// Platform Z torque from the start of closing, over the successful trials (`torque_trials`).
  int torque_trials = 0;
  double median_peak_abs_mz_nm = 0.0;
  double mean_peak_abs_mz_nm = 0.0;
  double mean_abs_mz_nm = 0.0;  ///< Mean of the trials' mean |Mz|.
  /// The grasp angle's distance (period 180°) to the oracle's on the same placement, over the
  /// `angle_trials` placements where both gave a grasp; 0 with none (and for the oracle itself).
  int angle_trials = 0;
  double median_angle_to_oracle_deg = 0.0;
  double mean_angle_to_oracle_deg = 0.0;
};

/// The whole series.
struct TrialsResult {
  std::string source;                 ///< GraspSource::name().
  std::vector<std::string> variants;  ///< GraspSource::variants().
  std::vector<TrialRecord> trials;
  double sim_time_s = 0.0;          ///< Simulated seconds: settling and grasp motions.
  double wall_time_s = 0.0;         ///< Wall-clock seconds their physics took (one thread, no rendering).
  long physics_steps = 0;           ///< Physics steps in sim_time_s / wall_time_s.
  int scenes_built = 0;             ///< Scenes constructed (one a placement and variant).
  double scene_build_wall_s = 0.0;  ///< Wall-clock seconds spent constructing them, in total.
  std::vector<SkippedObject> skipped;  ///< The object set's folders left out (TrialsParams::scene).

  /// Simulated seconds per wall-clock second of the physics.
  double realtime_factor() const { return wall_time_s > 0 ? sim_time_s / wall_time_s : 0.0; }
  /// Wall-clock seconds a physics step took, on average.
  double step_wall_s() const { return physics_steps > 0 ? wall_time_s / physics_steps : 0.0; }
  /// Wall-clock seconds constructing a scene took, on average; 0 when none was built.
  double scene_build_wall_s_mean() const {
    return scenes_built > 0 ? scene_build_wall_s / scenes_built : 0.0;
  }
  /// All trials of a variant.
  Tally Total(const std::string& variant) const;
  /// Per object, for a variant.
  std::map<std::string, Tally> PerObject(const std::string& variant) const;
  /// Success, torque and the angle against the "oracle" variant (when there is one), for a variant.
  VariantSummary Summarize(const std::string& variant) const;
};

/// The placement k of an object: (x, y, yaw) from (seed, object name, k).
struct Placement {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
};
Placement RandomPlacement(std::uint32_t seed, const std::string& object, int k, double half_range_m);

/// Runs every object × placement × variant of `source`. Each grasp starts from a freshly built
/// and settled scene, so the variants see identical placements.
/// @throws std::invalid_argument as TrialsParams::Validate.
TrialsResult RunGraspTrials(const TrialsParams& params, GraspSource& source);

/// The text report of `graspkit sim trials`: successes per object and variant, the success
/// rate, the median peak |Mz|, the median angle to the oracle's grasp, each failure with its
/// reason, and the realtime factor.
std::string FormatTrialsReport(const TrialsParams& params, const TrialsResult& result);

}  // namespace graspkit::sim
