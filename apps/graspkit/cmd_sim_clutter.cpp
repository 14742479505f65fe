// graspkit sim clutter: the clutter-removal benchmark of VGN / GIGA in the simulated cell
// (graspkit/benchmarks/clutter.h): packed or piled objects, grasped and removed one by one by the
// oracle and by the detector's pipeline (stage 1 alone, and fused).
#include <memory>

#include "commands.h"
#include "graspkit/sim/objects.h"
#include "graspkit/benchmarks/clutter.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/model_lookup.h"
#include "graspkit/benchmarks/clutter_pipeline.h"
#endif

namespace graspkit::cli {

void RegisterSimClutter(CLI::App& sim_cmd, Tier tier) {
  auto* cmd = sim_cmd.add_subcommand(
      "clutter", "Clutter removal (VGN/GIGA): grasp and remove packed or piled objects until the table is clear");
  struct Opts {
    sim::ClutterParams p;  // --objects-per-scene, --rounds, --seed, --max-steps
    sim::CellSpec cell;
    std::string scenes = "packed", objects = "fit", variants = "oracle,stage1,fused,refined", model, failures;
    int threads = 2;
    bool json = false, rendered_masks = false, depth_noise = false, vary_looks = false;
  };
  auto o = std::make_shared<Opts>();
  sim::ClutterParams& p = o->p;
  cmd->add_option("--scenes", o->scenes, "packed (upright, side by side; default) or pile (dropped on each other)");
  cmd->add_option("--objects-per-scene", p.objects_per_scene, "Objects a round starts with (default 5)")
      ->check(IntRange(-1000000, 1000000));
  cmd->add_option("--rounds", p.rounds, "Rounds per variant (default 10)")->check(IntRange(1, 100000));
  cmd->add_option("--seed", p.seed, "Seed: round r depends on (seed, r) only")->check(Seed32());
  cmd->add_option("--objects", o->objects, "The pool: fit (those the gripper can close on; default), all, or NAME,...");
  cmd->add_option("--variants", o->variants, "Planners: oracle, stage1, fused, refined, comma-separated (default all)");
  cmd->add_option("--model", o->model, "Detector model (default: the shipped one)");
  cmd->add_flag("--depth-noise", o->depth_noise, "The benchmark's camera: structured-light depth noise, light and colours per round");
  cmd->add_option("--failures", o->failures, "Write a contact sheet of the failed grasps here (PNG)");
  if (tier == Tier::kLab) {
    cmd->add_option("--threads", o->threads, "Threads of the detector (default 2)")->check(Threads());
    cmd->add_flag("--vary-looks", o->vary_looks, "Light and platform colour drawn per round");
    cmd->add_option("--max-steps", p.max_steps, "Step limit of a round (default twice the objects)")
        ->check(IntRange(1, 100000));
    cmd->add_flag("--rendered-masks", o->rendered_masks, "Objects from the renderer instead of the model's masks");
    cmd->add_flag("--jaw-check", p.jaw_check, "Skip grasps whose jaws land on something or close on air (depth)");
  }
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  AddObjectSetOptions(cmd, o->cell, tier == Tier::kLab);
  cmd->callback([o] {
    // Everything the command line can get wrong is checked before the model loads.
    sim::ClutterParams& p = o->p;
    p.scene_type = ForFlag("--scenes", [&] { return sim::ParseClutterSceneType(o->scenes); });
    const std::vector<std::string> variants =
        ForFlag("--variants", [&] { return sim::ParseClutterVariants(o->variants); });
    p.scene = SceneFrom(o->cell);
    p.objects = o->objects == "fit" && p.scene.object_set.empty() ? sim::ClutterObjectNames(p.scene.gripper.max_opening_m)
                                                                  : sim::CellObjectNames(p.scene, o->objects);
    if (p.objects_per_scene < 1) {
      throw UsageError("--objects-per-scene: must be >= 1, got " + std::to_string(p.objects_per_scene));
    }
    if (o->depth_noise) p.depth_noise = sim::DepthNoiseParams{};
    p.vary_looks = o->vary_looks || o->depth_noise;
    if (!o->failures.empty()) CheckImageOutput("--failures", o->failures);
    p.keep_failure_frames = !o->failures.empty();
    p.Validate();  // its std::invalid_argument: a usage error (exit code 2)
    const bool detector = variants.size() > 1 || variants.front() != "oracle";
#ifdef GRASPKIT_HAS_NETS
    PipelineParams base;
    if (detector) base.model = nets::ResolveModelFile(o->model);
    base.detector.threads = o->threads;
    const sim::ClutterPlanners planners = sim::MakeClutterPlanners(variants, p, base, o->rendered_masks);
    const sim::ClutterResult r = sim::RunClutter(p, variants, planners.planners);
#else
    if (detector) {
      throw UsageError("--variants " + o->variants +
                       ": this graspkit was built without the detector (configure with -DGRASPKIT_WITH_NETS=ON)");
    }
    const sim::ClutterResult r = sim::RunClutter(p, variants, {{"oracle", sim::MakeOracleClutterPlanner(p.jaw_check)}});
#endif
    if (!o->failures.empty()) WriteImageAtomic(o->failures, sim::ClutterFailureSheet(r));
    nlohmann::json j = sim::ClutterJson(p, r);
#ifdef GRASPKIT_HAS_NETS
    j["model"] = detector ? nlohmann::json(base.model.string()) : nlohmann::json(nullptr);
#endif
    j["masks"] = o->rendered_masks ? "rendered" : "predicted";
    PrintReport(o->json, j, sim::FormatClutterReport(p, r));
  });
}

}  // namespace graspkit::cli
