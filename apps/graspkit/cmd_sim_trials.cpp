// graspkit sim trials: grasp-and-lift trials at random placements, by the oracle and, beside it,
// by the detector from the rendered image (graspkit::sim_bridge).
#include <cstdio>
#include <limits>
#include <memory>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/sim/grasp_source.h"
#include "graspkit/sim/trials.h"
#include "graspkit/benchmarks/results_json.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/sim_bridge/nets_frame_detector.h"
#include "graspkit/nets/model_lookup.h"
#endif

namespace graspkit::cli {
namespace {

// The grasp detector behind `sim trials --detector` (graspkit::sim_bridge). "default" is the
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
  SimDetector d = sim::MakeNetsFrameDetector(nets::ResolveModelPath(model == "default" ? std::string() : model), options);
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
    int placements = 10, threads = 2, clutter = 1;
    std::uint32_t seed = 1;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--objects", o->objects, "all, table2 (default; the whole --object-set), paper, or NAME,NAME,...");
  cmd->add_option("--placements", o->placements, "Random placements of each object (default 10)")->check(IntRange(1, 10000));
  cmd->add_option("--clutter", o->clutter, "Objects a scene, 1 to 6: grasped and removed in turn (default 1)")
      ->check(IntRange(1, 6));
  cmd->add_option("--seed", o->seed, "Seed of the placements (default 1)")->check(Seed(std::numeric_limits<std::uint32_t>::max()));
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
    sim::TrialsParams p;
    p.scene = SceneFrom(o->cell);
    p.objects = sim::CellObjectNames(p.scene, o->objects == "table2" && !p.scene.object_set.empty() ? "all" : o->objects);
    p.placements = o->placements;
    p.clutter = o->clutter;
    p.seed = o->seed;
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
    if (o->json) {
      nlohmann::json j = sim::TrialsJson(r);
      if (detector.calls() > 0) {
        j["detector"] = {{"model", detector.params.model.string()},
                         {"pick", sim::ToString(detector.params.pick)},
                         {"describe", detector.describe},
                         {"detections", detector.calls()},
                         {"first_ms", detector.frame_ms->front()},
                         {"mean_ms", detector.mean_ms_after_first()}};
      }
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
