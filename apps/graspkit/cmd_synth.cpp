// graspkit synth: synthetic scenes with simulation-verified grasp labels, in Cornell's layout
// (graspkit::synth, synth.h).
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <functional>
#include <string>
#include <tuple>

#include "commands.h"
#include "graspkit/synth/synth.h"

namespace graspkit::cli {
namespace {

// One line on stderr after each scene (sim::FormatSynthProgress): redrawn in place on a
// terminal, else a line every tenth.
struct SynthProgressBar {
  bool quiet, tty = isatty(fileno(stderr)) != 0;
  int last_tenth = -1;
  void operator()(int done, int total, const sim::SynthSummary& s) {
    if (quiet || (!tty && 10 * done / total == last_tenth && done != total)) return;
    last_tenth = 10 * done / total;
    std::fprintf(stderr, "%s%s%s", tty ? "\r" : "", sim::FormatSynthProgress(done, total, s).c_str(),
                 tty && done != total ? "" : "\n");
    std::fflush(stderr);
  }
};

}  // namespace

void RegisterSynth(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "synth", "Synthetic RGB-D scenes in Cornell's layout, each grasp label checked by a simulated lift");
  struct Opts {
    sim::SynthParams p;  // --n, --seed, --grasps-per-object, --jobs
    std::string out, objects = "all", shard = "1/1";
    sim::CellSpec cell;
    int max_objects = 3;
    bool json = false, quiet = false, depth_noise = false;
  };
  auto o = std::make_shared<Opts>();
  sim::SynthParams& p = o->p;
  cmd->add_option("--n", p.scenes, "How many scenes")
      ->required()
      ->check(IntRange(1, sim::kSynthLastId - sim::kSynthFirstId + 1));
  cmd->add_option("-o,--out", o->out, "A new or empty folder for them (pcd2000r.png, d.tiff, cpos.txt, ...)")->required();
  cmd->add_option("--seed", p.seed, "Seed (default 1): the same seed and options give the same bytes")
      ->check(Seed32());
  cmd->add_option("--objects", o->objects, "all (default), table2, paper, or NAME,NAME,... (of --object-set)");
  cmd->add_option("--max-objects", o->max_objects, "Each scene holds 1 to this many objects (default 3)")
      ->check(IntRange(1, 254));
  cmd->add_option("--grasps-per-object", p.max_candidates, "Grasps tried on each object (default 6)")
      ->check(IntRange(1, 50));
  cmd->add_option("--jobs", p.jobs, "Scenes made in parallel (default 1; the output is the same)")
      ->check(Threads());
  cmd->add_option("--shard", o->shard, "K/N: only shard K of N (a job array's task; the N folders hold the whole set)");
  cmd->add_option("--assets", o->cell.assets, "Use the high-fidelity cell (UR5e, 2F-85, YCB objects) from this folder");
  AddObjectSetOptions(cmd, o->cell, false);
  cmd->add_flag("--depth-noise", o->depth_noise, "The benchmark's camera: structured-light depth noise (sim clutter's)");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  cmd->callback([o, cmd] {
    sim::SynthParams& p = o->p;
    std::tie(p.shard, p.shards) =
        ForFlag("--shard", [&] { return sim::ParseSynthShard(o->shard, p.scenes); });
    p.scene = SceneFrom(o->cell);
    p.objects = ForFlag("--objects", [&] { return sim::SynthObjectsFromSpec(o->objects, p.scene); });
    if (o->depth_noise) p.depth_noise = sim::DepthNoiseParams{};
    const bool given = cmd->count("--max-objects") > 0;
    p.max_objects = ForFlag("--max-objects " + std::to_string(o->max_objects),
                            [&] { return sim::SynthMaxObjects(p, o->max_objects, given, o->objects); });
    // RunSynth checks p (its std::invalid_argument: a usage error) before it writes anything.
    SynthProgressBar bar{o->quiet};
    const sim::SynthSummary s = sim::RunSynth(p, o->out, std::ref(bar));
    PrintReport(o->json, sim::SynthSummaryJson(p, o->out, s), sim::FormatSynthSummary(p, o->out, s));
  });
}

}  // namespace graspkit::cli
