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

nlohmann::json SummaryJson(const sim::SynthParams& p, const std::string& out, const sim::SynthSummary& s) {
  nlohmann::json per_object = nlohmann::json::object();
  for (const auto& [name, t] : s.per_object)
    per_object[name] = {{"candidates", t.candidates}, {"positive", t.positive}};
  return {{"out", out},
          {"scenes", s.scenes},
          {"first", sim::SynthSampleName(s.first_id)},
          {"last", sim::SynthSampleName(s.last_id)},
          {"seed", p.seed},
          {"jobs", p.jobs},
          {"objects", s.objects},
          {"dropped_objects", s.dropped_objects},
          {"positive", s.positive},
          {"negative", s.negative},
          {"success_rate", s.success_rate()},
          {"left_out", {{"unreachable", s.unreachable}, {"no_depth", s.no_depth}}},
          {"per_object", per_object},
          {"wall_s", s.wall_s},
          {"scenes_per_s", s.scenes_per_s()}};
}

}  // namespace

void RegisterSynth(CLI::App& app) {
  auto* cmd = app.add_subcommand("synth",
                                 "Synthetic RGB-D scenes of the built-in objects (or of their YCB models, "
                                 "--assets) with grasp labels verified by a simulated lift, in Cornell's "
                                 "layout");
  struct Opts {
    std::string out, objects = "all", assets;
    int n = 0, max_objects = 3, grasps = 6, jobs = 1;
    std::uint32_t seed = 1;
    bool json = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--n", o->n, "Number of scenes")
      ->required()
      ->check(IntRange(1, sim::kSynthLastId - sim::kSynthFirstId + 1));
  cmd->add_option(
         "-o,--out", o->out,
         "A new or empty folder: pcdNNNNr.png, d.tiff (metres), cpos.txt, cneg.txt, mask.png, boxes.json, "
         "camera.json, X_BC.json per scene, from pcd2000")
      ->required();
  cmd->add_option("--seed", o->seed, "Seed (default 1): the same seed and options give the same bytes")
      ->check(Seed(std::numeric_limits<std::uint32_t>::max()));
  cmd->add_option("--objects", o->objects,
                  "all (default; with --assets the four with YCB models), table2, paper, or NAME,NAME,...");
  cmd->add_option("--max-objects", o->max_objects, "K: each scene holds 1..K objects (default 3)")
      ->check(IntRange(1, 254));
  cmd->add_option("--grasps-per-object", o->grasps,
                  "At most this many grasp candidates an object are executed (default 6)")
      ->check(IntRange(1, 50));
  cmd->add_option("--jobs", o->jobs,
                  "Scenes generated in parallel (threads, default 1; the output does not depend on it)")
      ->check(Threads());
  cmd->add_option("--assets", o->assets,
                  "Scenes of the YCB models (banana, wrench, screwdriver, hammer) in the high-fidelity cell "
                  "(Menagerie UR5e + Robotiq 2F-85) from this folder (shared/assets/mujoco)");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  cmd->callback([o, cmd] {
    sim::SynthParams p;
    try {
      p.objects = sim::ObjectNamesFromSpec(o->objects);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--objects: ") + e.what());
    }
    const bool ycb = !o->assets.empty();
    int max_objects = o->max_objects;
    if (ycb) {
      std::string with_model;
      for (const std::string& name : sim::BuiltinObjectNames())
        if (sim::HasHighFidelityModel(name)) with_model += (with_model.empty() ? "" : ", ") + name;
      if (o->objects == "all") {
        p.objects.erase(
            std::remove_if(p.objects.begin(), p.objects.end(),
                           [](const std::string& name) { return !sim::HasHighFidelityModel(name); }),
            p.objects.end());
      }
      for (const std::string& name : p.objects) {
        if (!sim::HasHighFidelityModel(name)) {
          throw UsageError("--objects: " + name + " has no YCB model (with --assets: " + with_model + ")");
        }
      }
      std::error_code ec;
      if (!fs::is_directory(o->assets, ec)) throw DataError("--assets: no such folder: " + o->assets);
      p.scene.fidelity = sim::SceneFidelity::kHighFidelity;
      p.scene.asset_dir = o->assets;
      // Each YCB model is placed at most once a scene: the default K shrinks to the list.
      if (cmd->count("--max-objects") == 0)
        max_objects = std::min(max_objects, static_cast<int>(p.objects.size()));
    }
    p.scenes = o->n;
    p.seed = o->seed;
    p.max_candidates = o->grasps;
    p.jobs = o->jobs;
    const int fit = sim::SynthMaxObjectsThatFit(p);
    if (max_objects > fit) {
      char clearance[32];
      std::snprintf(clearance, sizeof clearance, "%g", 100 * p.clearance_m);
      throw UsageError("--max-objects " + std::to_string(max_objects) + ": at most " + std::to_string(fit) +
                       (fit == 1 ? " object" : " objects") + " of '" + o->objects + "'" +
                       (fit == 1 ? " fits" : " fit") + " on the platform with " + clearance +
                       " cm between them (in 9 of 10 random scenes" +
                       (ycb ? "; each YCB model at most once a scene)" : ")"));
    }
    p.max_objects = max_objects;
    p.Validate();
    // Nothing already there is overwritten.
    std::error_code ec;
    if (fs::exists(o->out, ec)) {
      if (!fs::is_directory(o->out, ec)) throw DataError("--out " + o->out + ": exists and is not a folder");
      long entries = 0;
      for (auto it = fs::directory_iterator(o->out, ec); !ec && it != fs::directory_iterator();
           it.increment(ec)) {
        ++entries;
      }
      if (entries > 0) {
        throw DataError("--out " + o->out + ": the folder is not empty (" + std::to_string(entries) +
                        " entries); synth writes only into a new or empty folder");
      }
    }
    SynthProgressBar bar(o->quiet);
    const sim::SynthSummary s = sim::RunSynth(
        p, o->out,
        [&bar](int done, int total, const sim::SynthSummary& so_far) { bar(done, total, so_far); });
    if (o->json) {
      PrintJson(SummaryJson(p, o->out, s));
      return;
    }
    std::printf("wrote %d scenes to %s (%s..%s): %d objects", s.scenes, o->out.c_str(),
                sim::SynthSampleName(s.first_id).c_str(), sim::SynthSampleName(s.last_id).c_str(), s.objects);
    if (s.dropped_objects > 0) std::printf(" (%d more drawn found no free place)", s.dropped_objects);
    std::printf("\ngrasps executed: %d lifted (positive, %.1f %%), %d not (negative)", s.positive,
                100.0 * s.success_rate(), s.negative);
    if (s.unreachable + s.no_depth > 0) {
      std::printf("; left out: %d out of the arm's reach, %d without depth", s.unreachable, s.no_depth);
    }
    std::printf("\n");
    for (const auto& [name, t] : s.per_object)
      std::printf("  %-14s %4d/%-4d lifted\n", name.c_str(), t.positive, t.candidates);
    std::printf("%.1f s, %.2f scenes/s with %d job%s\n", s.wall_s, s.scenes_per_s(), p.jobs,
                p.jobs == 1 ? "" : "s");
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
