// What `graspkit synth` reports, and the objects it may place.
#include <algorithm>

#include <nlohmann/json.hpp>

#include "graspkit/core/text.h"
#include "graspkit/synth/synth.h"

namespace graspkit::sim {

std::vector<std::string> SynthObjectsFromSpec(const std::string& spec, bool high_fidelity) {
  std::vector<std::string> names = ObjectNamesFromSpec(spec);
  if (!high_fidelity) return names;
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

nlohmann::json SynthSummaryJson(const SynthParams& p, const std::filesystem::path& out, const SynthSummary& s) {
  nlohmann::json per_object = nlohmann::json::object();
  for (const auto& [name, t] : s.per_object) per_object[name] = {{"candidates", t.candidates}, {"positive", t.positive}};
  return {{"out", out.string()},
          {"scenes", s.scenes},
          {"first", SynthSampleName(s.first_id)},
          {"last", SynthSampleName(s.last_id)},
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

std::string FormatSynthSummary(const SynthParams& p, const std::filesystem::path& out, const SynthSummary& s) {
  std::string t;
  Appendf(&t, "wrote %d scenes to %s (%s..%s): %d objects", s.scenes, out.string().c_str(),
          SynthSampleName(s.first_id).c_str(), SynthSampleName(s.last_id).c_str(), s.objects);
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
