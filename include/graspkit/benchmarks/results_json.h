#pragma once
/// @file
/// The simulation's results as JSON, as `graspkit sim trials --json`, `sim torque --json` and
/// `sim render --json` print them (graspkit::benchmarks: the sim layer itself carries no JSON).

#include <nlohmann/json_fwd.hpp>

#include "graspkit/sim/torque_experiment.h"
#include "graspkit/sim/trials.h"
#include "graspkit/sim_bridge/render_look.h"

namespace graspkit::sim {

/// The object set's skipped folders: [{"object", "reason"}].
nlohmann::json SkippedJson(const std::vector<SkippedObject>& skipped);

/// One variant's summary: success_rate, per_object {name: {trials, success}}, torque {trials,
/// median_peak_abs_mz_nm, mean_peak_abs_mz_nm, mean_abs_mz_nm} and, for a variant other than the
/// oracle with angles, angle_to_oracle {trials, median_deg, mean_deg}.
nlohmann::json VariantJson(const TrialsResult& result, const std::string& variant);

/// The headline variant's VariantJson (the last variant: the system's own grasp) with source,
/// realtime_factor, sim_time_s, wall_time_s, physics_steps, step_wall_s, scenes_built,
/// scene_build_wall_s, variant, "skipped" (SkippedJson), "variants" (every variant's, when there are several) and each
/// trial's record.
nlohmann::json TrialsJson(const TrialsResult& result);

/// {"object", "runs": [{angle_error_deg, peak_abs_mz_nm, mean_abs_mz_nm, outcome, message,
/// sim_time_s, wall_time_s}], "skipped" (SkippedJson)}.
nlohmann::json TorqueJson(const TorqueExperimentResult& result);

/// `sim render --json` less the command's "object": {"written", "oracle_grasp" (GraspToJson),
/// "render_wall_s", "trial": the oracle's outcome, or null without trial frames}.
nlohmann::json RenderLookJson(const RenderLookResult& result);

}  // namespace graspkit::sim
