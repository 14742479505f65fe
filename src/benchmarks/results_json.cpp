#include "graspkit/benchmarks/results_json.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"

namespace graspkit::sim {

namespace {
nlohmann::json TallyJson(const Tally& t) { return {{"trials", t.trials}, {"success", t.success}}; }
}  // namespace

nlohmann::json VariantJson(const TrialsResult& r, const std::string& variant) {
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [name, t] : r.PerObject(variant)) per[name] = TallyJson(t);
  const VariantSummary s = r.Summarize(variant);
  nlohmann::json j = {{"success_rate", s.tally.rate()},
                      {"per_object", per},
                      {"torque",
                       {{"trials", s.torque_trials},
                        {"median_peak_abs_mz_nm", s.median_peak_abs_mz_nm},
                        {"mean_peak_abs_mz_nm", s.mean_peak_abs_mz_nm},
                        {"mean_abs_mz_nm", s.mean_abs_mz_nm}}}};
  if (variant != "oracle" && s.angle_trials > 0) {
    j["angle_to_oracle"] = {{"trials", s.angle_trials},
                            {"median_deg", s.median_angle_to_oracle_deg},
                            {"mean_deg", s.mean_angle_to_oracle_deg}};
  }
  // The flat summary the stage-2 comparison reads (the same numbers as above).
  j["trials"] = s.tally.trials;
  j["median_peak_abs_mz_nm"] = s.median_peak_abs_mz_nm;
  j["median_angle_to_oracle_deg"] =
      variant == "oracle" ? nlohmann::json(0.0) : (s.angle_trials > 0 ? nlohmann::json(s.median_angle_to_oracle_deg) : nlohmann::json(nullptr));
  return j;
}

nlohmann::json SkippedJson(const std::vector<SkippedObject>& skipped) {
  nlohmann::json j = nlohmann::json::array();
  for (const SkippedObject& s : skipped) j.push_back({{"object", s.folder}, {"reason", s.reason}});
  return j;
}

nlohmann::json TrialsJson(const TrialsResult& r) {
  // The headline is the system's own grasp: the fused angle once stage 2 exists (the pipeline's
  // default; "refined" is measured beside it), else the detector's last variant, else the oracle.
  const bool has_fused = std::find(r.variants.begin(), r.variants.end(), "fused") != r.variants.end();
  const std::string primary = has_fused ? std::string("fused") : r.variants.back();
  nlohmann::json j = VariantJson(r, primary);
  j["source"] = r.source;
  j["realtime_factor"] = r.realtime_factor();
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["physics_steps"] = r.physics_steps;
  j["step_wall_s"] = r.step_wall_s();
  j["scenes_built"] = r.scenes_built;
  j["scene_build_wall_s"] = r.scene_build_wall_s_mean();
  j["variant"] = primary;
  j["skipped"] = SkippedJson(r.skipped);
  if (r.variants.size() > 1) {
    nlohmann::json v = nlohmann::json::object();
    for (const std::string& name : r.variants) v[name] = VariantJson(r, name);
    j["variants"] = v;
  }
  nlohmann::json trials = nlohmann::json::array();
  for (const TrialRecord& t : r.trials) {
    trials.push_back({{"object", t.object},
                      {"placement", t.placement},
                      {"variant", t.variant},
                      {"x_m", t.x_m},
                      {"y_m", t.y_m},
                      {"yaw_deg", RadToDeg(t.yaw_rad)},
                      {"grasp", t.has_grasp ? GraspToJson(t.grasp) : nlohmann::json(nullptr)},
                      {"outcome", ToString(t.outcome)},
                      {"success", t.outcome == TrialOutcome::kSuccess},
                      {"message", t.message},
                      {"lift_m", t.lift_m},
                      {"peak_abs_mz_nm", t.peak_abs_mz_nm},
                      {"mean_abs_mz_nm", t.mean_abs_mz_nm},
                      {"sim_time_s", t.sim_time_s},
                      {"wall_time_s", t.wall_time_s}});
  }
  j["trials"] = trials;
  return j;
}

nlohmann::json TorqueJson(const TorqueExperimentResult& r) {
  nlohmann::json runs = nlohmann::json::array();
  for (const TorqueRun& run : r.runs) {
    runs.push_back({{"angle_error_deg", run.angle_error_deg},
                    {"peak_abs_mz_nm", run.peak_abs_mz_nm},
                    {"mean_abs_mz_nm", run.mean_abs_mz_nm},
                    {"outcome", ToString(run.outcome)},
                    {"message", run.message},
                    {"sim_time_s", run.sim_time_s},
                    {"wall_time_s", run.wall_time_s}});
  }
  return {{"object", r.object}, {"runs", runs}, {"skipped", SkippedJson(r.skipped)}};
}

nlohmann::json RenderLookJson(const RenderLookResult& r) {
  return {{"written", r.written},
          {"oracle_grasp", GraspToJson(r.oracle_grasp)},
          {"render_wall_s", r.render_wall_s},
          {"trial", r.trial_outcome.empty() ? nlohmann::json() : nlohmann::json(r.trial_outcome)}};
}

}  // namespace graspkit::sim
