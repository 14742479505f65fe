// graspkit synth: synthetic scenes with simulation-verified grasp labels, in Cornell's layout
// (graspkit::synth, synth.h).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "commands.h"
#include "graspkit/core/error.h"

#ifdef GRASPKIT_HAS_SIM
#include "graspkit/core/text.h"
#include "graspkit/sim/objects.h"
#include "graspkit/synth/synth.h"
#endif

namespace graspkit::cli {

#ifdef GRASPKIT_HAS_SIM
namespace {

namespace fs = std::filesystem;

// One line on stderr after each scene: redrawn in place on a terminal, else a line every tenth.
class SynthProgressBar {
 public:
  explicit SynthProgressBar(bool quiet) : quiet_(quiet), tty_(isatty(fileno(stderr)) != 0) {}
  void operator()(int done, int total, const sim::SynthSummary& s) {
    if (quiet_) return;
    const int tenth = 10 * done / total;
    if (!tty_ && tenth == last_tenth_ && done != total) return;
    last_tenth_ = tenth;
    constexpr int kWidth = 24;
    const int filled = kWidth * done / total;
    const double eta = s.wall_s / done * (total - done);
    std::fprintf(stderr, "%ssynth [%s%s] %d/%d scenes, %d/%d grasps lifted, %.2f scenes/s, eta %s%s",
                 tty_ ? "\r" : "", std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, '.').c_str(), done, total, s.positive, s.positive + s.negative,
                 s.scenes_per_s(), FormatClock(eta).c_str(), tty_ && done != total ? "" : "\n");
    std::fflush(stderr);
  }

 private:
  bool quiet_, tty_;
  int last_tenth_ = -1;
};

}  // namespace

void RegisterSynth(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "synth", "Synthetic RGB-D scenes in Cornell's layout, each grasp label checked by a simulated lift");
  struct Opts {
    std::string out, objects = "all", assets;
    int n = 0, max_objects = 3, grasps = 6, jobs = 1;
    std::uint32_t seed = 1;
    bool json = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--n", o->n, "How many scenes")->required()->check(IntRange(1, sim::kSynthLastId - sim::kSynthFirstId + 1));
  cmd->add_option("-o,--out", o->out, "A new or empty folder for them (pcd2000r.png, d.tiff, cpos.txt, ...)")->required();
  cmd->add_option("--seed", o->seed, "Seed (default 1): the same seed and options give the same bytes")
      ->check(Seed(std::numeric_limits<std::uint32_t>::max()));
  cmd->add_option("--objects", o->objects, "all (default), table2, paper, or NAME,NAME,...");
  cmd->add_option("--max-objects", o->max_objects, "Each scene holds 1 to this many objects (default 3)")
      ->check(IntRange(1, 254));
  cmd->add_option("--grasps-per-object", o->grasps, "Grasps tried on each object (default 6)")->check(IntRange(1, 50));
  cmd->add_option("--jobs", o->jobs, "Scenes made in parallel (default 1; the output is the same)")->check(Threads());
  cmd->add_option("--assets", o->assets, "Use the YCB models from this folder (shared/assets/mujoco)");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  cmd->callback([o, cmd] {
    sim::SynthParams p;
    const bool ycb = !o->assets.empty();
    try {
      p.objects = sim::SynthObjectsFromSpec(o->objects, ycb);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--objects: ") + e.what());
    }
    int max_objects = o->max_objects;
    if (ycb) {
      std::error_code ec;
      if (!fs::is_directory(o->assets, ec)) throw DataError("--assets: no such folder: " + o->assets);
      p.scene.fidelity = sim::SceneFidelity::kHighFidelity;
      p.scene.asset_dir = o->assets;
      // Each YCB model is placed at most once a scene: the default K shrinks to the list.
      if (cmd->count("--max-objects") == 0) max_objects = std::min(max_objects, static_cast<int>(p.objects.size()));
    }
    p.scenes = o->n;
    p.seed = o->seed;
    p.max_candidates = o->grasps;
    p.jobs = o->jobs;
    const int fit = sim::SynthMaxObjectsThatFit(p);
    if (max_objects > fit) {
      std::string gap;
      Appendf(&gap, "%g", 100 * p.clearance_m);
      throw UsageError("--max-objects " + std::to_string(max_objects) + ": at most " + std::to_string(fit) +
                       (fit == 1 ? " object" : " objects") + " of '" + o->objects + "'" + (fit == 1 ? " fits" : " fit") +
                       " on the platform with " + gap +
                       " cm between them (in 9 of 10 random scenes" + (ycb ? "; each YCB model at most once a scene)" : ")"));
    }
    p.max_objects = max_objects;
    p.Validate();
    SynthProgressBar bar(o->quiet);
    const sim::SynthSummary s =
        sim::RunSynth(p, o->out, [&bar](int done, int total, const sim::SynthSummary& so_far) { bar(done, total, so_far); });
    if (o->json) {
      PrintJson(sim::SynthSummaryJson(p, o->out, s));
    } else {
      std::printf("%s", sim::FormatSynthSummary(p, o->out, s).c_str());
    }
  });
}

#else

void RegisterSynth(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("synth", "Synthetic scenes with simulation-verified labels (not in this build)");
  cmd->allow_extras();
  cmd->callback(
      [] { throw DataError("this graspkit was built without MuJoCo (libmujoco-dev) and EGL: no synth"); });
}

#endif

}  // namespace graspkit::cli
