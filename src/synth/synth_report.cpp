// What `graspkit synth` reports, and the objects it may place.
#include <algorithm>

#include <nlohmann/json.hpp>

#include "graspkit/core/text.h"
#include "graspkit/synth/synth.h"

namespace graspkit::sim {
namespace {

nlohmann::json SkippedJson(const ObjectSet& set) {
  nlohmann::json j = nlohmann::json::array();
  for (const SkippedObject& s : set.skipped) j.push_back({{"object", s.folder}, {"reason", s.reason}});
  return j;
}

}  // namespace

std::vector<std::string> SynthObjectsFromSpec(const std::string& spec, const SceneParams& cell) {
  if (!cell.object_set.empty()) return CellObjectNames(cell, spec);
  std::vector<std::string> names = ObjectNamesFromSpec(spec);
  if (cell.fidelity != SceneFidelity::kHighFidelity) return names;
  std::string with_model;
  for (const std::string& name : BuiltinObjectNames())
    if (HasHighFidelityModel(name)) with_model += (with_model.empty() ? "" : ", ") + name;
  if (spec == "all") {
    names.erase(std::remove_if(names.begin(), names.end(), [](const std::string& n) { return !HasHighFidelityModel(n); }),
                names.end());
  }
  for (const std::string& name : names) {
    if (!HasHighFidelityModel(name)) {
      throw std::invalid_argument(name + " has no YCB model (those with one: " + with_model + ")");
    }
  }
  return names;
}

int SynthMaxObjects(const SynthParams& p, int requested, bool explicit_k, const std::string& spec) {
  const bool models = p.scene.fidelity == SceneFidelity::kHighFidelity;
  // Each model file is placed at most once a scene: the default K shrinks to the list.
  int k = requested;
  if (models && !explicit_k) k = std::min(k, static_cast<int>(p.objects.size()));
  const int fit = SynthMaxObjectsThatFit(p);
  if (k > fit) {
    std::string t;
    Appendf(&t, "at most %d object%s of '%s' fit%s on the platform with %g cm between them (in 9 of 10 random scenes%s)",
            fit, fit == 1 ? "" : "s", spec.c_str(), fit == 1 ? "s" : "", 100 * p.clearance_m,
            models ? "; each model at most once a scene" : "");
    throw std::invalid_argument(t);
  }
  return k;
}

std::string FormatSynthProgress(int done, int total, const SynthSummary& s) {
  constexpr int kWidth = 24;
  const int filled = kWidth * done / total;
  const double eta = done > 0 ? s.wall_s / done * (total - done) : 0.0;
  std::string t;
  Appendf(&t, "synth [%s%s] %d/%d scenes, %d/%d grasps lifted, %.2f scenes/s, eta %s", std::string(filled, '#').c_str(),
          std::string(kWidth - filled, '.').c_str(), done, total, s.positive, s.positive + s.negative,
          s.scenes_per_s(), FormatClock(eta).c_str());
  return t;
}

nlohmann::json SynthSummaryJson(const SynthParams& p, const std::filesystem::path& out, const SynthSummary& s) {
  nlohmann::json per_object = nlohmann::json::object();
  for (const auto& [name, t] : s.per_object) per_object[name] = {{"candidates", t.candidates}, {"positive", t.positive}};
  return {{"out", out.string()},
          {"scenes", s.scenes},
          {"first", SynthSampleName(s.first_id)},
          {"last", SynthSampleName(s.last_id)},
          {"shard", std::to_string(p.shard) + "/" + std::to_string(p.shards)},
          {"seed", p.seed},
          {"jobs", p.jobs},
          {"objects", s.objects},
          {"dropped_objects", s.dropped_objects},
          {"positive", s.positive},
          {"negative", s.negative},
          {"success_rate", s.success_rate()},
          {"left_out", {{"unreachable", s.unreachable}, {"no_depth", s.no_depth}}},
          {"per_object", per_object},
          {"skipped", SkippedJson(p.scene.object_set)},
          {"wall_s", s.wall_s},
          {"scenes_per_s", s.scenes_per_s()}};
}

std::string FormatSynthSummary(const SynthParams& p, const std::filesystem::path& out, const SynthSummary& s) {
  std::string t;
  Appendf(&t, "wrote %d scenes to %s (%s..%s): %d objects", s.scenes, out.string().c_str(),
          SynthSampleName(s.first_id).c_str(), SynthSampleName(s.last_id).c_str(), s.objects);
  if (p.shards > 1) Appendf(&t, " [shard %d/%d]", p.shard, p.shards);
  if (s.dropped_objects > 0) Appendf(&t, " (%d more drawn found no free place)", s.dropped_objects);
  Appendf(&t, "\ngrasps executed: %d lifted (positive, %.1f %%), %d not (negative)", s.positive,
          100.0 * s.success_rate(), s.negative);
  if (s.unreachable + s.no_depth > 0) {
    Appendf(&t, "; left out: %d out of the arm's reach, %d without depth", s.unreachable, s.no_depth);
  }
  t += "\n";
  for (const auto& [name, tally] : s.per_object)
    Appendf(&t, "  %-14s %4d/%-4d lifted\n", name.c_str(), tally.positive, tally.candidates);
  Appendf(&t, "%.1f s, %.2f scenes/s with %d job%s\n", s.wall_s, s.scenes_per_s(), p.jobs, p.jobs == 1 ? "" : "s");
  return t;
}

}  // namespace graspkit::sim
