// graspkit sim clutter: the clutter-removal benchmark of VGN / GIGA in the simulated cell
// (graspkit/benchmarks/clutter.h): packed or piled objects, grasped and removed one by one by the
// oracle and by the detector's pipeline (stage 1 alone, and fused).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "commands.h"
#include "graspkit/sim/objects.h"
#include "graspkit/benchmarks/clutter.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/model_lookup.h"
#include "graspkit/benchmarks/clutter_pipeline.h"
#endif

namespace graspkit::cli {

void RegisterSimClutter(CLI::App& sim_cmd) {
  auto* cmd = sim_cmd.add_subcommand(
      "clutter", "Clutter removal (VGN/GIGA): grasp and remove packed or piled objects until the table is clear");
  struct Opts {
    CellOpts cell;
    std::string scenes = "packed", objects = "fit", variants = "oracle,stage1,fused", model;
    int objects_per_scene = 5, rounds = 10, threads = 2, max_steps = 0;
    std::uint32_t seed = 1;
    bool json = false, rendered_masks = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--scenes", o->scenes, "packed (upright, side by side; default) or pile (dropped on each other)");
  cmd->add_option("--objects-per-scene", o->objects_per_scene, "Objects a round starts with (default 5)")
      ->check(IntRange(-1000000, 1000000));
  cmd->add_option("--rounds", o->rounds, "Rounds (scenes) per variant (default 10)")->check(IntRange(1, 100000));
  cmd->add_option("--seed", o->seed, "Seed: round r's scene depends on (seed, r) only")
      ->check(Seed(std::numeric_limits<std::uint32_t>::max()));
  cmd->add_option("--objects", o->objects,
                  "The pool a round draws from: fit (the built-ins that fit the gripper; default), all, table2, "
                  "paper, or NAME,NAME,...");
  cmd->add_option("--variants", o->variants,
                  "Planners, comma-separated: oracle, stage1 (the pipeline's top-ranked grasp), fused (the "
                  "pipeline's per-object grasps with eq 11); default all three");
  cmd->add_option("--model", o->model, "Detector model (default: $GRASPKIT_MODEL or the shipped models/default.pt)");
  cmd->add_option("--threads", o->threads, "Threads of the detector (1 to 256)")->check(Threads());
  cmd->add_option("--max-steps", o->max_steps, "Step limit of a round (default twice --objects-per-scene)")
      ->check(IntRange(1, 100000));
  cmd->add_flag("--rendered-masks", o->rendered_masks,
                "Objects from the renderer's segmentation instead of the model's predicted masks");
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  cmd->callback([o] {
    // Everything the command line can get wrong is checked before the model loads.
    sim::ClutterParams p;
    try {
      p.scene_type = sim::ParseClutterSceneType(o->scenes);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--scenes: ") + e.what());
    }
    p.scene = SceneFrom(o->cell);
    p.objects = o->objects == "fit" ? sim::ClutterObjectNames(p.scene.gripper.max_opening_m)
                                    : sim::ObjectNamesFromSpec(o->objects);
    if (o->objects_per_scene < 1) {
      throw UsageError("--objects-per-scene: must be >= 1, got " + std::to_string(o->objects_per_scene));
    }
    p.objects_per_scene = o->objects_per_scene;
    p.rounds = o->rounds;
    p.seed = o->seed;
    p.max_steps = o->max_steps;
    try {
      p.Validate();
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    std::vector<std::string> variants;
    {
      std::stringstream ss(o->variants);
      std::string v;
      while (std::getline(ss, v, ',')) {
        if (v != "oracle" && v != "stage1" && v != "fused") {
          throw UsageError("--variants: unknown variant '" + v + "' (expected oracle, stage1 or fused)");
        }
        if (std::find(variants.begin(), variants.end(), v) == variants.end()) variants.push_back(v);
      }
      if (variants.empty()) throw UsageError("--variants: expected oracle, stage1 and/or fused, got \"\"");
    }
    const bool detector = variants.size() > 1 || variants.front() != "oracle";
    std::map<std::string, sim::ClutterPlanner> planners;
    planners["oracle"] = sim::MakeOracleClutterPlanner();
#ifdef GRASPKIT_HAS_NETS
    std::vector<std::unique_ptr<GraspPipeline>> pipelines;
    std::filesystem::path model;
    if (detector) {
      model = nets::ResolveModelPath(o->model);
      if (!std::filesystem::is_regular_file(model)) {
        throw DataError("--model: no such model file: " + model.string());
      }
      const sim::Scene probe(p.scene);  // the cell's table height and fingertip reach
      PipelineParams base;
      base.model = model;
      base.detector.threads = o->threads;
      for (const std::string& v : variants) {
        if (v == "oracle") continue;
        base.variant = ParseGraspVariant(v);
        pipelines.push_back(std::make_unique<GraspPipeline>(sim::PipelineParamsForScene(probe, p.trial, base)));
        planners[v] = sim::MakePipelineClutterPlanner(*pipelines.back(), o->rendered_masks);
      }
    }
#else
    if (detector) {
      throw UsageError("--variants " + o->variants +
                       ": this graspkit was built without the detector (configure with -DGRASPKIT_WITH_NETS=ON)");
    }
#endif
    const sim::ClutterResult r = sim::RunClutter(p, variants, planners);
    if (o->json) {
      nlohmann::json j = sim::ClutterJson(p, r);
#ifdef GRASPKIT_HAS_NETS
      j["model"] = detector ? nlohmann::json(model.string()) : nlohmann::json(nullptr);
#endif
      j["masks"] = o->rendered_masks ? "rendered" : "predicted";
      PrintJson(j);
      return;
    }
    std::printf("%s", sim::FormatClutterReport(p, r).c_str());
  });
}

}  // namespace graspkit::cli
