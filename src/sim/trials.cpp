#include "graspkit/sim/trials.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <utility>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/core/stats.h"
#include "graspkit/core/text.h"
#include "graspkit/sim/layout.h"
#include "graspkit/sim/renderer.h"

namespace graspkit::sim {
namespace {

// A uniform double in [0, 1) from mt19937's output, which the standard fixes bit for bit
// (std::uniform_real_distribution is implementation-defined).
double Uniform01(std::mt19937& g) { return (static_cast<double>(g()) + 0.5) / 4294967296.0; }

std::uint32_t NameHash(const std::string& s) {
  std::uint32_t h = 2166136261u;  // FNV-1a
  for (unsigned char c : s) h = (h ^ c) * 16777619u;
  return h;
}

// Object j of a clutter scene of n: its cell of the 3-wide grid, 15 cm x 12 cm apart
// (layout.h's GridOffset), jittered by +-2 cm with a random yaw, drawn again (up to 100 times) until
// its footprint keeps the layout's gap to those already placed; when no draw does, the one
// farthest from them. The first draw is RandomPlacement(seed, key, k, 0.02)'s.
Placement ClutterGridPlacement(std::uint32_t seed, const std::string& key, int k, int j, int n,
                               const Footprint& footprint, std::vector<PlacedFootprint>* placed) {
  std::seed_seq seq{seed, NameHash(key), static_cast<std::uint32_t>(k)};
  std::mt19937 g(seq);
  const Eigen::Vector2d cell = GridOffset(j, n, 3, Eigen::Vector2d(0.15, 0.12));
  Placement best;
  PlacedFootprint best_footprint;
  double best_gap = -1e300;
  for (int draw = 0; draw < 100; ++draw) {
    Placement p;
    p.x_m = (2 * Uniform01(g) - 1) * 0.02 + cell.x();
    p.y_m = (2 * Uniform01(g) - 1) * 0.02 + cell.y();
    p.yaw_rad = (2 * Uniform01(g) - 1) * kPi;
    const PlacedFootprint f = PlaceFootprint(footprint, {p.x_m, p.y_m, p.yaw_rad});
    double gap = 1e300;
    for (const PlacedFootprint& o : *placed) gap = std::min(gap, FootprintGap(o, f));
    if (gap > best_gap) {
      best = p;
      best_footprint = f;
      best_gap = gap;
    }
    if (gap > kDefaultObjectGap_m) break;
  }
  placed->push_back(best_footprint);
  return best;
}

}  // namespace

void TrialsParams::Validate() const {
  GRASPKIT_CHECK_ARG(!objects.empty(), "trials need at least one object");
  for (const std::string& o : objects) CellObject(scene, o);
  GRASPKIT_CHECK_ARG(placements >= 1, "placements must be >= 1, got ", placements);
  GRASPKIT_CHECK_ARG(
      std::isfinite(placement_half_range_m) && placement_half_range_m >= 0 &&
          placement_half_range_m < std::min(scene.platform.half_size_m.x(), scene.platform.half_size_m.y()),
      "placement half range must be >= 0 and inside the platform, got ", placement_half_range_m);
  GRASPKIT_CHECK_ARG(std::isfinite(settle_s) && settle_s >= 0, "settle time must be >= 0, got ", settle_s);
  GRASPKIT_CHECK_ARG(clutter >= 1 && clutter <= 6, "clutter must be 1..6 objects a scene, got ", clutter);
  trial.Validate();
}

Placement RandomPlacement(std::uint32_t seed, const std::string& object, int k, double half_range_m) {
  std::seed_seq seq{seed, NameHash(object), static_cast<std::uint32_t>(k)};
  std::mt19937 g(seq);
  Placement p;
  p.x_m = (2 * Uniform01(g) - 1) * half_range_m;
  p.y_m = (2 * Uniform01(g) - 1) * half_range_m;
  p.yaw_rad = (2 * Uniform01(g) - 1) * kPi;
  return p;
}

Tally TrialsResult::Total(const std::string& variant) const {
  Tally t;
  for (const TrialRecord& r : trials) {
    if (r.variant != variant) continue;
    ++t.trials;
    t.success += r.outcome == TrialOutcome::kSuccess;
  }
  return t;
}

std::map<std::string, Tally> TrialsResult::PerObject(const std::string& variant) const {
  std::map<std::string, Tally> m;
  for (const TrialRecord& r : trials) {
    if (r.variant != variant) continue;
    Tally& t = m[r.object];
    ++t.trials;
    t.success += r.outcome == TrialOutcome::kSuccess;
  }
  return m;
}

VariantSummary TrialsResult::Summarize(const std::string& variant) const {
  VariantSummary s;
  s.tally = Total(variant);
  std::map<std::pair<std::string, int>, const TrialRecord*> oracle;  // the first of each placement
  for (const TrialRecord& o : trials) {
    if (o.variant == "oracle" && o.has_grasp) oracle.emplace(std::make_pair(o.object, o.placement), &o);
  }
  std::vector<double> peaks, means, angles;
  for (const TrialRecord& r : trials) {
    if (r.variant != variant) continue;
    if (r.outcome == TrialOutcome::kSuccess) {
      peaks.push_back(r.peak_abs_mz_nm);
      means.push_back(r.mean_abs_mz_nm);
    }
    if (variant == "oracle" || !r.has_grasp) continue;
    const auto o = oracle.find({r.object, r.placement});
    if (o != oracle.end())
      angles.push_back(RadToDeg(GraspAngleDistance(r.grasp.theta, o->second->grasp.theta)));
  }
  s.torque_trials = static_cast<int>(peaks.size());
  s.median_peak_abs_mz_nm = Median(peaks);
  s.mean_peak_abs_mz_nm = Mean(peaks);
  s.mean_abs_mz_nm = Mean(means);
  s.angle_trials = static_cast<int>(angles.size());
  s.median_angle_to_oracle_deg = Median(angles);
  s.mean_angle_to_oracle_deg = Mean(angles);
  return s;
}

TrialsResult RunGraspTrials(const TrialsParams& params, GraspSource& source) {
  params.Validate();
  TrialsResult result;
  result.source = source.name();
  result.variants = source.variants();
  result.skipped = params.scene.object_set.skipped;
  GraspTrialParams tp = params.trial;
  tp.lift = true;
  const int n_objects = static_cast<int>(params.objects.size());
  for (int i = 0; i < n_objects; ++i) {
    const std::string& name = params.objects[i];
    for (int k = 0; k < params.placements; ++k) {
      // The scene's objects: the one under test, then (with clutter) the ones after it.
      std::vector<ObjectPlacement> all;
      std::vector<Placement> placed;
      std::vector<PlacedFootprint> footprints;
      for (int j = 0; j < params.clutter; ++j) {
        const std::string& other = params.objects[(i + j) % n_objects];
        const Footprint footprint = FootprintOf(CellObject(params.scene, other));
        const Placement pl =
            params.clutter == 1
                ? RandomPlacement(params.seed, name, k, params.placement_half_range_m)
                : ClutterGridPlacement(params.seed, name + "/" + std::to_string(j) + "/" + other, k, j,
                                       params.clutter, footprint, &footprints);
        ObjectPlacement op;
        op.model = CellObject(params.scene, other);
        op.x_m = pl.x_m;
        op.y_m = pl.y_m;
        op.yaw_rad = pl.yaw_rad;
        op.fixed = false;
        all.push_back(op);
        placed.push_back(pl);
      }
      for (int step = 0; step < params.clutter; ++step) {
        const std::string& target = params.objects[(i + step) % n_objects];
        const Placement& pl = placed[step];
        SceneParams sp = params.scene;
        sp.objects.assign(all.begin() + step, all.end());  // the ones grasped before are removed
        // Settling is physics too: it counts in the realtime factor.
        auto fresh_scene = [&] {
          using Clock = std::chrono::steady_clock;
          const auto build0 = Clock::now();
          auto s = std::make_unique<Scene>(sp);
          const auto wall0 = Clock::now();
          result.scene_build_wall_s += std::chrono::duration<double>(wall0 - build0).count();
          ++result.scenes_built;
          s->Settle(params.settle_s);
          result.wall_time_s += std::chrono::duration<double>(Clock::now() - wall0).count();
          result.sim_time_s += s->time();
          result.physics_steps += std::lround(s->time() / s->timestep());
          return s;
        };
        std::unique_ptr<Scene> scene = fresh_scene();
        RenderedFrame frame;
        GraspQuery query;
        query.scene = scene.get();
        query.object = 0;
        if (source.needs_image()) {
          Renderer renderer(*scene);
          frame = renderer.Render(*scene);
          query.frame = &frame;
        }
        std::vector<GraspCandidate> candidates;
        std::string failure;
        try {
          candidates = source.Propose(query);
        } catch (const DataError& e) {
          failure = e.what();
        }
        for (size_t v = 0; v < result.variants.size(); ++v) {
          TrialRecord rec;
          rec.object = target;
          rec.placement = k;
          rec.variant = result.variants[v];
          rec.x_m = pl.x_m;
          rec.y_m = pl.y_m;
          rec.yaw_rad = pl.yaw_rad;
          if (v >= candidates.size() || !candidates[v].failure.empty()) {
            rec.outcome = TrialOutcome::kMissed;
            rec.message = v < candidates.size() ? candidates[v].failure
                          : failure.empty()     ? "the source gave no grasp"
                                                : failure;
            result.trials.push_back(rec);
            continue;
          }
          const GraspCandidate& c = candidates[v];
          rec.grasp = c.grasp;
          rec.has_grasp = true;
          if (v > 0) scene = fresh_scene();  // every variant starts from the same state
          GripperPose pose;
          try {
            pose = c.depth_m ? GraspToBaseAtDepth(c.grasp, *c.depth_m, scene->camera(), scene->X_BC())
                             : GraspToBase(c.grasp, frame.depth_view(), scene->camera(), scene->X_BC());
          } catch (const DataError& e) {
            rec.outcome = TrialOutcome::kMissed;
            rec.message = e.what();
            result.trials.push_back(rec);
            continue;
          }
          const GraspTrialResult r = RunGraspTrial(*scene, 0, pose, tp);
          rec.outcome = r.outcome;
          rec.message = r.message;
          rec.lift_m = r.lift_m;
          const TorqueStats s = ZTorqueStats(r.log, r.close_start_s);
          rec.peak_abs_mz_nm = s.peak_abs_mz_nm;
          rec.mean_abs_mz_nm = s.mean_abs_mz_nm;
          rec.sim_time_s = r.end_s;
          rec.wall_time_s = r.wall_time_s;
          result.sim_time_s += r.end_s;
          result.wall_time_s += r.wall_time_s;
          result.physics_steps += r.physics_steps;
          result.trials.push_back(rec);
        }
      }
    }
  }
  return result;
}

std::string FormatTrialsReport(const TrialsParams& p, const TrialsResult& r) {
  std::string out;
  Appendf(&out, "graspkit sim trials: %s grasps, %zu objects x %d placements (seed %u), %s\n",
          r.source.c_str(), p.objects.size(), p.placements, p.seed, DescribeCell(p.scene).c_str());
  Appendf(&out, "%-14s", "object");
  for (const std::string& v : r.variants) Appendf(&out, " %10s", v.c_str());
  Appendf(&out, "\n");
  for (const std::string& name : p.objects) {
    Appendf(&out, "%-14s", name.c_str());
    for (const std::string& v : r.variants) {
      const Tally t = r.PerObject(v)[name];
      Appendf(&out, " %7d/%-2d", t.success, t.trials);
    }
    Appendf(&out, "\n");
  }
  Appendf(&out, "%-14s", "success rate");
  for (const std::string& v : r.variants) Appendf(&out, " %9.1f%%", 100.0 * r.Total(v).rate());
  Appendf(&out, "   (paper, real robot: 88.3%%)\n");
  Appendf(&out, "%-14s", "median |Mz|");
  for (const std::string& v : r.variants) Appendf(&out, " %7.4f Nm", r.Summarize(v).median_peak_abs_mz_nm);
  Appendf(&out, "   (peak from closing on, successful trials)\n");
  if (r.variants.size() > 1) {
    Appendf(&out, "%-14s", "angle-oracle");
    for (const std::string& v : r.variants) {
      const VariantSummary s = r.Summarize(v);
      if (v == "oracle" || s.angle_trials == 0) {
        Appendf(&out, " %10s", "-");
      } else {
        Appendf(&out, " %8.1f d", s.median_angle_to_oracle_deg);
      }
    }
    Appendf(&out, "   (median angle to the oracle's grasp, degrees)\n");
  }
  for (const TrialRecord& t : r.trials) {
    if (t.outcome != TrialOutcome::kSuccess) {
      Appendf(&out, "  %s #%d (%s): %s: %s\n", t.object.c_str(), t.placement, t.variant.c_str(),
              ToString(t.outcome), t.message.c_str());
    }
  }
  Appendf(&out, "realtime factor %.1f (simulated s per wall-clock s of physics, one thread)\n",
          r.realtime_factor());
  return out;
}

}  // namespace graspkit::sim
