// graspkit sim trials: grasp-and-lift trials at random placements, by the oracle and, beside it,
// by the detector from the rendered image (graspkit::sim_bridge).
#include <memory>

#include "commands.h"
#include "graspkit/benchmarks/results_json.h"
#include "graspkit/sim/grasp_source.h"
#include "graspkit/sim/trials.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/model_lookup.h"
#include "graspkit/sim_bridge/nets_frame_detector.h"
#endif

namespace graspkit::cli {

void RegisterSimTrials(CLI::App& sim_cmd) {
  auto* cmd =
      sim_cmd.add_subcommand("trials", "Table 2 in simulation: grasp-and-lift trials at random placements");
  struct Opts {
    sim::TrialsParams p;  // --placements, --clutter, --seed
    sim::CellSpec cell;
    std::string objects = "table2", detector, pick = "centroid";
    int threads = 2;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--objects", o->objects, "all, table2 (default; the whole --object-set), paper, or NAME,NAME,...");
  cmd->add_option("--placements", o->p.placements, "Random placements of each object (default 10)")
      ->check(IntRange(1, 10000));
  cmd->add_option("--clutter", o->p.clutter,
                  "Objects a scene, 1 to 6: grasped and removed in turn (default 1)")
      ->check(IntRange(1, 6));
  cmd->add_option("--seed", o->p.seed, "Seed of the placements (default 1)")->check(Seed32());
  auto* det = cmd->add_option("--detector", o->detector, "Also grasp through this model ('default': the shipped one), beside the oracle");
  det->check([](const std::string& v) { return v.empty() ? std::string("needs a model path or 'default'") : ""; });
  cmd->add_option("--threads", o->threads, "Threads of the detector (default 2)")->check(Threads())->needs(det);
  cmd->add_option("--pick", o->pick, "The detector's grasp on the object: score (the best) or centroid (default)")
      ->check(CLI::IsMember({"score", "centroid"}))
      ->needs(det);
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  AddObjectSetOptions(cmd, o->cell, false);
  cmd->callback([o] {
    // Everything the command line can get wrong is checked before the model loads.
    sim::TrialsParams& p = o->p;
    p.scene = SceneFrom(o->cell);
    p.objects = sim::CellObjectNames(
        p.scene, o->objects == "table2" && !p.scene.object_set.empty() ? "all" : o->objects);
    p.Validate();
#ifdef GRASPKIT_HAS_NETS
    // "default" is the model `graspkit detect` uses without --model.
    sim::NetsFrameDetector detector;
    std::unique_ptr<sim::GraspSource> source;
    if (!o->detector.empty()) {
      nets::DetectorOptions options;
      options.threads = o->threads;
      detector = sim::MakeNetsFrameDetector(
          nets::ResolveModelPath(o->detector == "default" ? "" : o->detector), options);
      detector.params.pick = sim::ParseGraspPick(o->pick);
      detector.params.with_oracle = true;
      source = sim::MakeDetectorGraspSource(detector.params);
    } else {
      source = sim::MakeOracleGraspSource();
    }
#else
    if (!o->detector.empty()) {
      throw UsageError(
          "--detector " + o->detector +
          ": this graspkit was built without the detector (configure with -DGRASPKIT_WITH_NETS=ON)");
    }
    const std::unique_ptr<sim::GraspSource> source = sim::MakeOracleGraspSource();
#endif
    const sim::TrialsResult r = sim::RunGraspTrials(p, *source);
    nlohmann::json j = sim::TrialsJson(r);
    std::string text = sim::FormatTrialsReport(p, r);
#ifdef GRASPKIT_HAS_NETS
    if (detector.calls() > 0) {
      j["detector"] = sim::NetsFrameDetectorJson(detector);
      text += sim::FormatNetsFrameDetector(detector);
    }
#endif
    PrintReport(o->json, j, text);
  });
}

}  // namespace graspkit::cli
