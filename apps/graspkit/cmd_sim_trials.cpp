// graspkit sim trials: grasp-and-lift trials at random placements, by the oracle and, beside it,
// by the detector from the rendered image (graspkit::sim_detector).
#include <cstdio>
#include <memory>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/sim/grasp_source.h"
#include "graspkit/sim/trials.h"
#include "sim_commands.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/sim_detector/nets_frame_detector.h"
#endif

namespace graspkit::cli {
namespace {

nlohmann::json TallyJson(const sim::Tally& t) { return {{"trials", t.trials}, {"success", t.success}}; }

nlohmann::json VariantJson(const sim::TrialsResult& r, const std::string& variant) {
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [name, t] : r.PerObject(variant)) per[name] = TallyJson(t);
  const sim::VariantSummary s = r.Summarize(variant);
  nlohmann::json j = {{"success_rate", s.tally.rate()},
                      {"per_object", per},
                      {"torque", {{"trials", s.torque_trials},
                                  {"median_peak_abs_mz_nm", s.median_peak_abs_mz_nm},
                                  {"mean_peak_abs_mz_nm", s.mean_peak_abs_mz_nm},
                                  {"mean_abs_mz_nm", s.mean_abs_mz_nm}}}};
  if (variant != "oracle" && s.angle_trials > 0) {
    j["angle_to_oracle"] = {{"trials", s.angle_trials},
                            {"median_deg", s.median_angle_to_oracle_deg},
                            {"mean_deg", s.mean_angle_to_oracle_deg}};
  }
  return j;
}

// The grasp detector behind `sim trials --detector` (graspkit::sim_detector). "default" is the
// model `graspkit detect` uses without --model.
#ifdef GRASPKIT_HAS_NETS
using SimDetector = sim::NetsFrameDetector;
#else
struct SimDetector {
  sim::DetectorSourceParams params;
  std::string describe;
  std::shared_ptr<std::vector<double>> frame_ms = std::make_shared<std::vector<double>>();
  int calls() const { return 0; }
  double mean_ms_after_first() const { return 0.0; }
};
#endif

SimDetector MakeSimDetector(const std::string& model, int threads, const std::string& pick) {
  const sim::GraspPick grasp_pick = sim::ParseGraspPick(pick);
#ifdef GRASPKIT_HAS_NETS
  nets::DetectorOptions options;
  options.threads = threads;
  SimDetector d = sim::MakeNetsFrameDetector(ResolveModel(model == "default" ? std::string() : model), options);
  d.params.pick = grasp_pick;
  d.params.with_oracle = true;
  return d;
#else
  (void)threads;
  (void)grasp_pick;
  throw UsageError("--detector " + model +
                   ": this graspkit was built without the detector (configure with -DGRASPKIT_WITH_NETS=ON)");
#endif
}

}  // namespace

void RegisterSimTrials(CLI::App& sim_cmd) {
  auto* cmd =
      sim_cmd.add_subcommand("trials", "Table 2 in simulation: grasp-and-lift trials at random placements");
  struct Opts {
    CellOpts cell;
    std::string objects = "table2", detector, pick = "centroid";
    int placements = 10, threads = 2;
    std::uint32_t seed = 1;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--objects", o->objects, "all, table2 (default), paper, or NAME,NAME,...");
  cmd->add_option("--placements", o->placements, "Random placements an object")->check(CLI::Range(1, 10000));
  cmd->add_option("--seed", o->seed, "Seed of the placements");
  auto* det = cmd->add_option("--detector", o->detector,
                              "Also grasp from the rendered image through this detector model ('default': the "
                              "one `graspkit detect` uses without --model) and compare it with the oracle over "
                              "the same placements");
  det->check([](const std::string& v) { return v.empty() ? std::string("needs a model path or 'default'") : ""; });
  cmd->add_option("--threads", o->threads, "Threads of the detector")->check(CLI::Range(1, 256))->needs(det);
  cmd->add_option("--pick", o->pick,
                  "Which detected grasp on the object: score (the best, the paper's rule) or centroid (of those "
                  "scoring at least half the best, the nearest to the object's centroid)")
      ->check(CLI::IsMember({"score", "centroid"}))
      ->needs(det);
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  cmd->callback([o] {
    // Everything the command line can get wrong is checked before the model loads.
    sim::TrialsParams p;
    p.objects = sim::ObjectNamesFromSpec(o->objects);
    p.placements = o->placements;
    p.seed = o->seed;
    p.scene = SceneFrom(o->cell);
    p.Validate();
    std::unique_ptr<sim::GraspSource> source;
    SimDetector detector;
    if (!o->detector.empty()) {
      detector = MakeSimDetector(o->detector, o->threads, o->pick);
      source = sim::MakeDetectorGraspSource(detector.params);
    } else {
      source = sim::MakeOracleGraspSource();
    }
    const sim::TrialsResult r = sim::RunGraspTrials(p, *source);
    // The headline is the system's own grasp: the detector's last variant (the fused angle once
    // stage 2 exists), else the oracle.
    const std::string primary = r.variants.back();
    if (o->json) {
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
      if (detector.calls() > 0) {
        j["detector"] = {{"model", detector.params.model.string()},
                         {"pick", sim::ToString(detector.params.pick)},
                         {"describe", detector.describe},
                         {"detections", detector.calls()},
                         {"first_ms", detector.frame_ms->front()},
                         {"mean_ms", detector.mean_ms_after_first()}};
      }
      if (r.variants.size() > 1) {
        nlohmann::json v = nlohmann::json::object();
        for (const std::string& name : r.variants) v[name] = VariantJson(r, name);
        j["variants"] = v;
      }
      nlohmann::json trials = nlohmann::json::array();
      for (const sim::TrialRecord& t : r.trials) {
        trials.push_back({{"object", t.object},
                          {"placement", t.placement},
                          {"variant", t.variant},
                          {"x_m", t.x_m},
                          {"y_m", t.y_m},
                          {"yaw_deg", RadToDeg(t.yaw_rad)},
                          {"grasp", t.has_grasp ? GraspToJson(t.grasp) : nlohmann::json(nullptr)},
                          {"outcome", sim::ToString(t.outcome)},
                          {"success", t.outcome == sim::TrialOutcome::kSuccess},
                          {"message", t.message},
                          {"lift_m", t.lift_m},
                          {"peak_abs_mz_nm", t.peak_abs_mz_nm},
                          {"mean_abs_mz_nm", t.mean_abs_mz_nm},
                          {"sim_time_s", t.sim_time_s},
                          {"wall_time_s", t.wall_time_s}});
      }
      j["trials"] = trials;
      PrintJson(j);
      return;
    }
    std::printf("%s", sim::FormatTrialsReport(p, r).c_str());
    if (detector.calls() > 0) {
      std::printf("detector: %s, %.1f ms a frame after the first (%.0f ms) over %d frames\n",
                  detector.describe.c_str(), detector.mean_ms_after_first(), detector.frame_ms->front(), detector.calls());
    }
  });
}

}  // namespace graspkit::cli
