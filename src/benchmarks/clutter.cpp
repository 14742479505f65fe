#include "graspkit/benchmarks/clutter.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
#include "graspkit/sim/grasp_source.h"
#include "graspkit/sim/layout.h"

namespace graspkit::sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// As trials.cpp: doubles from mt19937's output, which the standard fixes bit for bit.
double Uniform01(std::mt19937& g) { return (static_cast<double>(g()) + 0.5) / 4294967296.0; }

std::mt19937 RoundGenerator(std::uint32_t seed, int round, std::uint32_t stream) {
  std::seed_seq seq{seed, static_cast<std::uint32_t>(round), stream};
  return std::mt19937(seq);
}

// Radius of a sphere about O's origin that holds every geom.
double BoundingRadius(const ObjectModel& m) {
  double r = 0;
  for (const PrimitiveGeom& g : m.geoms) {
    switch (g.type) {
      case PrimitiveType::kBox:
      case PrimitiveType::kEllipsoid:
        r = std::max(r, g.p_O.norm() + g.size.norm());
        break;
      case PrimitiveType::kSphere:
        r = std::max(r, g.p_O.norm() + g.size.x());
        break;
      case PrimitiveType::kCapsule:
      case PrimitiveType::kCylinder:
        r = std::max(r, std::max(g.from_O.norm(), g.to_O.norm()) + g.size.x());
        break;
    }
  }
  return r;
}

// The round's objects: K distinct names of the pool, shuffled by (seed, round).
std::vector<std::string> DrawObjects(const ClutterParams& p, int round) {
  std::mt19937 g = RoundGenerator(p.seed, round, 1);
  std::vector<std::string> pool = p.objects;
  for (size_t i = pool.size(); i > 1; --i) {
    const size_t j = static_cast<size_t>(Uniform01(g) * i);
    std::swap(pool[i - 1], pool[std::min(j, i - 1)]);
  }
  pool.resize(p.objects_per_scene);
  return pool;
}

// Packed placements of `names` by the layout's one gap rule (graspkit/sim/layout.h), footprints
// 5 mm inside the platform; nothing after `attempts` tries of 100 poses an object.
std::optional<std::vector<ObjectPlacement>> PackedLayout(const ClutterParams& p, const std::vector<std::string>& names,
                                                         std::mt19937& g, int attempts) {
  std::vector<ObjectPlacement> out;
  std::vector<Footprint> footprints;
  for (const std::string& name : names) {
    ObjectPlacement op;
    op.model = CellObject(p.scene, name);
    footprints.push_back(FootprintOf(op.model));
    out.push_back(op);
  }
  PackParams pack;
  pack.area_half_m = p.scene.platform.half_size_m - Vector2d::Constant(0.005);
  pack.gap_m = p.packed_gap_m;
  pack.tries_per_object = 100;
  pack.stop_at_first_miss = true;
  const auto draw = [&] {
    PlanarPose pose;
    pose.x_m = (2 * Uniform01(g) - 1) * p.packed_half_range_m.x();
    pose.y_m = (2 * Uniform01(g) - 1) * p.packed_half_range_m.y();
    pose.yaw_rad = (2 * Uniform01(g) - 1) * kPi;
    return pose;
  };
  for (int attempt = 0; attempt < attempts; ++attempt) {
    const std::vector<std::optional<PlanarPose>> poses = PackFootprints(footprints, pack, draw);
    if (!std::all_of(poses.begin(), poses.end(), [](const auto& q) { return q.has_value(); })) continue;
    for (size_t i = 0; i < out.size(); ++i) {
      out[i].x_m = poses[i]->x_m;
      out[i].y_m = poses[i]->y_m;
      out[i].yaw_rad = poses[i]->yaw_rad;
    }
    return out;
  }
  return std::nullopt;
}

// A uniformly distributed rotation (Shoemake's method).
Eigen::Matrix3d RandomRotation(std::mt19937& g) {
  const double u1 = Uniform01(g), u2 = 2 * kPi * Uniform01(g), u3 = 2 * kPi * Uniform01(g);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3))
      .normalized()
      .toRotationMatrix();
}

bool BelowPlatform(const Scene& scene, int i) { return scene.ObjectCom(i).z() < scene.platform_top_z() - 0.005; }

}  // namespace

const char* ToString(ClutterSceneType type) { return type == ClutterSceneType::kPacked ? "packed" : "pile"; }

ClutterSceneType ParseClutterSceneType(const std::string& name) {
  if (name == "packed") return ClutterSceneType::kPacked;
  if (name == "pile") return ClutterSceneType::kPile;
  throw std::invalid_argument("unknown scene type '" + name + "' (expected packed or pile)");
}

const char* ToString(ClutterFailure failure) {
  switch (failure) {
    case ClutterFailure::kNone:
      return "none";
    case ClutterFailure::kMissed:
      return "missed";
    case ClutterFailure::kSlipped:
      return "slipped";
    case ClutterFailure::kCollided:
      return "collided";
    case ClutterFailure::kUnreachable:
      return "unreachable";
  }
  return "unknown";
}

ClutterFailure ClassifyClutterFailure(const ClutterStepResult& s) {
  if (!s.executed || s.success()) return ClutterFailure::kNone;
  if (s.trial.outcome == TrialOutcome::kUnreachable) return ClutterFailure::kUnreachable;
  if (s.trial.outcome == TrialOutcome::kDropped) return ClutterFailure::kSlipped;
  if (!s.displaced.empty() || !s.fell_off.empty()) return ClutterFailure::kCollided;
  return ClutterFailure::kMissed;
}

const char* ToString(ClutterStop stop) {
  switch (stop) {
    case ClutterStop::kCleared:
      return "cleared";
    case ClutterStop::kFailures:
      return "failures";
    case ClutterStop::kStepLimit:
      return "step_limit";
    case ClutterStop::kNoGrasp:
      return "no_grasp";
  }
  return "unknown";
}

std::vector<std::string> ParseClutterVariants(const std::string& csv) {
  std::vector<std::string> variants;
  std::string v;
  for (size_t i = 0; i <= csv.size(); ++i) {
    if (i < csv.size() && csv[i] != ',') {
      v += csv[i];
      continue;
    }
    if (v.empty() && i == csv.size()) break;
    GRASPKIT_CHECK_ARG(v == "oracle" || v == "stage1" || v == "fused" || v == "refined", "unknown variant '", v,
                       "' (expected oracle, stage1, fused or refined)");
    if (std::find(variants.begin(), variants.end(), v) == variants.end()) variants.push_back(v);
    v.clear();
  }
  GRASPKIT_CHECK_ARG(!variants.empty(), "expected oracle, stage1, fused and/or refined, got \"\"");
  return variants;
}

std::vector<std::string> ClutterObjectNames(double max_opening_m) {
  std::vector<std::string> out;
  for (const std::string& name : BuiltinObjectNames()) {
    const Footprint f = FootprintOf(BuiltinObject(name));
    if (2 * f.half_m.minCoeff() < max_opening_m - 0.01) out.push_back(name);
  }
  return out;
}

void ClutterParams::Validate() const {
  GRASPKIT_CHECK_ARG(!objects.empty(), "clutter needs at least one object");
  std::set<std::string> seen;
  for (const std::string& o : objects) {
    CellObject(scene, o);
    GRASPKIT_CHECK_ARG(seen.insert(o).second, "object '", o, "' is listed twice (each object is in a scene once)");
  }
  GRASPKIT_CHECK_ARG(objects_per_scene >= 1, "objects per scene must be >= 1, got ", objects_per_scene);
  GRASPKIT_CHECK_ARG(objects_per_scene <= static_cast<int>(objects.size()), "objects per scene ", objects_per_scene,
                     " is more than the ", objects.size(), " objects to draw from");
  GRASPKIT_CHECK_ARG(rounds >= 1, "rounds must be >= 1, got ", rounds);
  GRASPKIT_CHECK_ARG(max_steps >= 0, "max steps must be >= 0 (0: twice the objects), got ", max_steps);
  GRASPKIT_CHECK_ARG(max_consecutive_failures >= 1, "max consecutive failures must be >= 1, got ",
                     max_consecutive_failures);
  const Vector2d platform_half = scene.platform.half_size_m;
  GRASPKIT_CHECK_ARG(packed_half_range_m.allFinite() && packed_half_range_m.minCoeff() > 0 &&
                         (packed_half_range_m - platform_half).maxCoeff() < 0,
                     "packed half range must be > 0 and inside the platform, got (", packed_half_range_m.x(), ", ",
                     packed_half_range_m.y(), ")");
  GRASPKIT_CHECK_ARG(std::isfinite(packed_gap_m) && packed_gap_m >= 0, "packed gap must be >= 0, got ", packed_gap_m);
  GRASPKIT_CHECK_ARG(std::isfinite(pile_half_range_m) && pile_half_range_m >= 0 &&
                         pile_half_range_m < platform_half.minCoeff() / 2,
                     "pile half range must be >= 0 and well inside the platform, got ", pile_half_range_m);
  GRASPKIT_CHECK_ARG(std::isfinite(pile_drop_gap_m) && pile_drop_gap_m >= 0, "pile drop gap must be >= 0, got ",
                     pile_drop_gap_m);
  GRASPKIT_CHECK_ARG(std::isfinite(pile_settle_s) && pile_settle_s > 0, "pile settle time must be > 0, got ",
                     pile_settle_s);
  GRASPKIT_CHECK_ARG(std::isfinite(settle_s) && settle_s >= 0, "settle time must be >= 0, got ", settle_s);
  trial.Validate();
  if (depth_noise) depth_noise->Validate();
  if (scene_type == ClutterSceneType::kPacked) {
    // Whether K objects fit at all: the largest K of the pool, many tries.
    std::vector<std::string> largest = objects;
    std::sort(largest.begin(), largest.end(), [this](const std::string& a, const std::string& b) {
      return FootprintOf(CellObject(scene, a)).area() > FootprintOf(CellObject(scene, b)).area();
    });
    largest.resize(objects_per_scene);
    std::mt19937 g = RoundGenerator(seed, -1, 7);
    GRASPKIT_CHECK_ARG(PackedLayout(*this, largest, g, 200).has_value(), "objects per scene ", objects_per_scene,
                       " do not fit side by side in the packed area (+-", packed_half_range_m.x(), " m x +-",
                       packed_half_range_m.y(), " m, gap ", packed_gap_m, " m)");
  }
}

SceneParams ClutterRoundCell(const ClutterParams& p, int round) {
  SceneParams cell = p.scene;
  if (!p.vary_looks) return cell;
  std::mt19937 g = RoundGenerator(p.seed, round, 5);
  DrawCellLooks(cell, [&g](double lo, double hi) { return lo + (hi - lo) * Uniform01(g); });
  return cell;
}

std::vector<ObjectPlacement> ClutterLayout(const ClutterParams& p, int round) {
  p.Validate();
  const std::vector<std::string> names = DrawObjects(p, round);
  std::mt19937 g = RoundGenerator(p.seed, round, 2);
  if (p.scene_type == ClutterSceneType::kPacked) {
    auto layout = PackedLayout(p, names, g, 200);
    GRASPKIT_CHECK_DATA(layout.has_value(), "no packed layout of ", names.size(), " objects found for round ", round);
    return *layout;
  }
  std::vector<ObjectPlacement> out;
  for (const std::string& name : names) {
    ObjectPlacement op;
    op.model = CellObject(p.scene, name);
    op.x_m = (2 * Uniform01(g) - 1) * p.pile_half_range_m;
    op.y_m = (2 * Uniform01(g) - 1) * p.pile_half_range_m;
    op.yaw_rad = (2 * Uniform01(g) - 1) * kPi;
    out.push_back(op);
  }
  return out;
}

std::vector<ClutterObject> SceneObjects(const Scene& scene) {
  std::vector<ClutterObject> out;
  for (int i = 0; i < scene.num_objects(); ++i) out.push_back({scene.object_name(i), scene.ObjectPose(i)});
  return out;
}

std::unique_ptr<Scene> BuildSceneWithObjects(const SceneParams& cell, const std::vector<ClutterObject>& objects,
                                             double settle_s) {
  SceneParams sp = cell;
  sp.objects.clear();
  const Vector2d half = cell.platform.half_size_m * 0.9;
  for (const ClutterObject& o : objects) {
    // The MJCF placement only has to be valid; the free joint takes the real pose below.
    ObjectPlacement op;
    op.model = CellObject(cell, o.name);
    const Vector3d p_PO = o.X_BO.translation() - cell.platform.p_BP;
    op.x_m = std::clamp(p_PO.x(), -half.x(), half.x());
    op.y_m = std::clamp(p_PO.y(), -half.y(), half.y());
    sp.objects.push_back(op);
  }
  auto scene = std::make_unique<Scene>(sp);
  for (int i = 0; i < scene->num_objects(); ++i) scene->SetObjectPose(i, objects[i].X_BO);
  scene->Forward();
  if (settle_s > 0) scene->Settle(settle_s);
  return scene;
}

std::unique_ptr<Scene> BuildClutterScene(const ClutterParams& p, int round) {
  const std::vector<ObjectPlacement> layout = ClutterLayout(p, round);
  const SceneParams cell = ClutterRoundCell(p, round);
  SceneParams sp = cell;
  if (p.scene_type == ClutterSceneType::kPacked) {
    sp.objects = layout;
    auto scene = std::make_unique<Scene>(sp);
    scene->Settle(p.settle_s);
    std::vector<ClutterObject> kept;
    for (int i = 0; i < scene->num_objects(); ++i) {
      if (!BelowPlatform(*scene, i)) kept.push_back({scene->object_name(i), scene->ObjectPose(i)});
    }
    if (static_cast<int>(kept.size()) == scene->num_objects()) return scene;
    return BuildSceneWithObjects(cell, kept, 0.0);
  }
  // The pile: drop one object after the other on top of those already there.
  std::mt19937 g = RoundGenerator(p.seed, round, 3);
  std::vector<ClutterObject> settled;
  for (const ObjectPlacement& op : layout) {
    double top = p.scene.platform.p_BP.z();
    for (const ClutterObject& o : settled) top = std::max(top, o.X_BO.translation().z() + BoundingRadius(CellObject(p.scene, o.name)));
    ClutterObject drop;
    drop.name = op.model.name;
    drop.X_BO.linear() = RandomRotation(g);
    drop.X_BO.translation() = p.scene.platform.p_BP + Vector3d(op.x_m, op.y_m, 0);
    drop.X_BO.translation().z() = top + BoundingRadius(op.model) + p.pile_drop_gap_m;
    std::vector<ClutterObject> now = settled;
    now.push_back(drop);
    auto scene = BuildSceneWithObjects(cell, now, p.pile_settle_s);
    settled.clear();
    for (int i = 0; i < scene->num_objects(); ++i) {
      if (!BelowPlatform(*scene, i)) settled.push_back({scene->object_name(i), scene->ObjectPose(i)});
    }
  }
  return BuildSceneWithObjects(cell, settled, p.settle_s);
}

ClutterPlanner MakeOracleClutterPlanner(bool alternatives) {
  return [alternatives](const Scene& scene, const RenderedFrame& frame) {
    (void)frame;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::pair<double, ClutterCandidate>> scored;
    std::string failure;
    const auto candidate = [&scene](int i, const OracleParams& op) {
      const GraspCandidate c = OracleGrasp(scene, i, op);
      ClutterCandidate cc;
      cc.object = i;
      cc.grasp = c.grasp;
      cc.grasp.score = scene.ObjectCom(i).z();
      cc.pose = GraspToBaseAtDepth(c.grasp, *c.depth_m, scene.camera(), scene.X_BC());
      return cc;
    };
    for (int i = 0; i < scene.num_objects(); ++i) {
      try {
        const ClutterCandidate cc = candidate(i, {});
        scored.emplace_back(cc.grasp.score, cc);
      } catch (const DataError& e) {
        failure = e.what();
        continue;
      }
      if (!alternatives) continue;
      // The perpendicular grasp, then the principal one off-centre; one that the camera's rays
      // do not find across the object is left out.
      OracleParams across, ahead, behind;
      across.closing_rotation_rad = kPi / 2;
      ahead.centre_shift_m = 0.015;
      behind.centre_shift_m = -0.015;
      for (const OracleParams& op : {across, ahead, behind}) {
        try {
          const ClutterCandidate cc = candidate(i, op);
          scored.emplace_back(cc.grasp.score, cc);
        } catch (const DataError&) {
        }
      }
    }
    std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    ClutterProposal p;
    for (auto& s : scored) p.ranked.push_back(s.second);
    if (p.ranked.empty()) p.failure = failure.empty() ? "no object in view" : failure;
    p.planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return p;
  };
}

JawClearanceParams JawClearanceParamsFor(const Scene& scene, const GraspTrialParams& trial, double u, double v) {
  JawClearanceParams jp;
  jp.max_opening_m = scene.max_opening_m();
  jp.opening_margin_m = trial.opening_margin_m;
  jp.jaw_width_m = scene.jaw_width_m();
  jp.finger_thickness_m = scene.finger_thickness_m();
  jp.grasp_depth_m = trial.grasp_depth_m;
  jp.tcp_to_fingertip_m = scene.tcp_to_fingertip_m();
  // The ray p_C = t·r (camera depth t) meets z_B = floor where X_BC's z row says so.
  const CameraIntrinsics& K = scene.camera();
  const Vector3d r((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
  const Eigen::Isometry3d& X_BC = scene.X_BC();
  const double down = X_BC.linear().row(2).dot(r);
  const double floor_z = scene.platform_top_z() + trial.fingertip_clearance_m;
  const double t = down < 0 ? (floor_z - X_BC.translation().z()) / down : -1;
  if (std::isfinite(t) && t > 0) jp.max_fingertip_depth_m = t;
  return jp;
}

JawClearance CheckClutterJaws(const Scene& scene, const RenderedFrame& frame, const Grasp& grasp,
                              const GraspTrialParams& trial) {
  return CheckJawClearance(grasp, frame.depth_view(), scene.camera(),
                           JawClearanceParamsFor(scene, trial, grasp.x, grasp.y));
}

ClutterProposal CheckProposalJaws(ClutterProposal proposal, const Scene& scene, const RenderedFrame& frame,
                                  const GraspTrialParams& trial) {
  if (proposal.ranked.empty()) return proposal;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> skipped;
  size_t clear = proposal.ranked.size();
  for (size_t k = 0; k < proposal.ranked.size(); ++k) {
    const ClutterCandidate& c = proposal.ranked[k];
    std::string reason;
    try {
      const JawClearance jc = CheckClutterJaws(scene, frame, c.grasp, trial);
      if (jc) {
        clear = k;
        break;
      }
      reason = jc.reason;
    } catch (const std::invalid_argument& e) {
      reason = e.what();
    }
    const std::string name =
        c.object >= 0 && c.object < scene.num_objects() ? scene.object_name(c.object) : std::string("background");
    skipped.push_back(name + " (" + reason + ")");
  }
  if (clear < proposal.ranked.size()) {
    std::rotate(proposal.ranked.begin(), proposal.ranked.begin() + static_cast<std::ptrdiff_t>(clear),
                proposal.ranked.begin() + static_cast<std::ptrdiff_t>(clear) + 1);
  }
  if (!skipped.empty()) {
    std::string note = clear < proposal.ranked.size()
                           ? "jaw check skipped " + std::to_string(skipped.size()) + ": "
                           : "jaw check: none of " + std::to_string(skipped.size()) +
                                 " candidates clear, executing the best: ";
    constexpr size_t kNamed = 3;
    for (size_t k = 0; k < skipped.size() && k < kNamed; ++k) note += (k ? "; " : "") + skipped[k];
    if (skipped.size() > kNamed) note += "; and " + std::to_string(skipped.size() - kNamed) + " more";
    proposal.jaw_note = note;
  }
  proposal.planning_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return proposal;
}

ClutterPlanner WithJawCheck(ClutterPlanner planner, const GraspTrialParams& trial) {
  return [planner = std::move(planner), trial](const Scene& scene, const RenderedFrame& frame) {
    return CheckProposalJaws(planner(scene, frame), scene, frame, trial);
  };
}

ClutterStepResult ClutterStep(Scene& scene, const ClutterPlanner& planner, const GraspTrialParams& trial,
                              const TrialObserver& observer, const ClutterCamera& camera) {
  GRASPKIT_CHECK_ARG(scene.num_objects() >= 1, "a clutter step needs a scene with objects");
  GRASPKIT_CHECK_ARG(static_cast<bool>(planner), "a clutter step needs a planner");
  GraspTrialParams tp = trial;
  tp.lift = true;
  tp.Validate();
  ClutterStepResult r;
  {
    Renderer renderer(scene);
    r.frame = renderer.Render(scene);
  }
  if (camera) camera(r.frame);
  try {
    r.proposal = planner(scene, r.frame);
  } catch (const DataError& e) {
    r.proposal = {};
    r.proposal.failure = e.what();
  }
  if (r.proposal.ranked.empty()) {
    if (r.proposal.failure.empty()) r.proposal.failure = "the planner found no grasp";
    return r;
  }
  const ClutterCandidate& best = r.proposal.ranked.front();
  r.target = best.object >= 0 && best.object < scene.num_objects() ? best.object : -1;
  std::vector<Vector3d> p0(scene.num_objects());
  for (int i = 0; i < scene.num_objects(); ++i) p0[i] = scene.ObjectCom(i);
  r.executed = true;
  r.trial = RunGraspTrial(scene, r.target >= 0 ? r.target : 0, best.pose, tp, observer);
  for (int i = 0; i < scene.num_objects(); ++i) {
    const Vector3d p = scene.ObjectCom(i);
    if (p.z() - p0[i].z() >= tp.success_lift_m) {
      r.lifted.push_back(i);
    } else if (BelowPlatform(scene, i)) {
      r.fell_off.push_back(i);
    } else if ((p - p0[i]).head<2>().norm() >= 0.02) {
      r.displaced.push_back(i);
    }
  }
  return r;
}

ClutterResult RunClutter(const ClutterParams& params, const std::vector<std::string>& variants,
                         const std::map<std::string, ClutterPlanner>& planners) {
  params.Validate();
  GRASPKIT_CHECK_ARG(!variants.empty(), "clutter needs at least one planner");
  for (const std::string& v : variants) {
    const auto it = planners.find(v);
    GRASPKIT_CHECK_ARG(it != planners.end() && it->second, "no planner for variant '", v, "'");
  }
  const auto wall0 = std::chrono::steady_clock::now();
  ClutterResult result;
  result.variants = variants;
  const double focal_px = params.scene.camera.fx;
  for (const std::string& v : variants) {
    const ClutterPlanner planner = params.jaw_check ? WithJawCheck(planners.at(v), params.trial) : planners.at(v);
    for (int round = 0; round < params.rounds; ++round) {
      ClutterRound rr;
      rr.round = round;
      rr.variant = v;
      std::unique_ptr<Scene> scene = BuildClutterScene(params, round);
      const SceneParams cell = ClutterRoundCell(params, round);
      for (int i = 0; i < scene->num_objects(); ++i) rr.objects.push_back(scene->object_name(i));
      int failures_in_a_row = 0;
      rr.stop = ClutterStop::kStepLimit;
      for (int step = 0;; ++step) {
        if (scene->num_objects() == 0) {
          rr.stop = ClutterStop::kCleared;
          break;
        }
        if (failures_in_a_row >= params.max_consecutive_failures) {
          rr.stop = ClutterStop::kFailures;
          break;
        }
        if (step >= params.step_limit()) {
          rr.stop = ClutterStop::kStepLimit;
          break;
        }
        ClutterCamera camera;
        if (params.depth_noise) {
          camera = [&params, focal_px, round, step](RenderedFrame& f) {
            ApplyDepthNoise(f, focal_px, *params.depth_noise, params.seed,
                            static_cast<std::uint32_t>(round) * 1000u + static_cast<std::uint32_t>(step));
          };
        }
        const ClutterStepResult s = ClutterStep(*scene, planner, params.trial, {}, camera);
        ClutterStepRecord rec;
        rec.step = step;
        rec.executed = s.executed;
        rec.planning_ms = s.proposal.planning_ms;
        if (!s.executed) {
          rec.message = s.proposal.failure;
          rr.steps.push_back(rec);
          rr.stop = ClutterStop::kNoGrasp;
          break;
        }
        if (s.target >= 0) rec.target = scene->object_name(s.target);
        for (int i : s.lifted) rec.lifted.push_back(scene->object_name(i));
        for (int i : s.fell_off) rec.fell_off.push_back(scene->object_name(i));
        // RunGraspTrial judged the target (object 0 for a grasp centred on the background); what
        // counts is whether anything came up.
        rec.outcome = s.trial.outcome;
        rec.message = s.trial.message;
        if (s.success()) {
          rec.outcome = TrialOutcome::kSuccess;
          rec.message = s.target >= 0 && s.lifted.front() == s.target ? "" : "lifted " + rec.lifted.front();
        } else if (s.target < 0 && s.trial.outcome != TrialOutcome::kUnreachable) {
          rec.outcome = TrialOutcome::kMissed;
          rec.message = "the grasp centre lay on no object and nothing came up";
        }
        if (!s.proposal.jaw_note.empty()) {
          rec.message = s.proposal.jaw_note + (rec.message.empty() ? "" : "; " + rec.message);
        }
        rec.peak_abs_mz_nm = ZTorqueStats(s.trial.log, s.trial.close_start_s).peak_abs_mz_nm;
        rec.grasp = s.proposal.ranked.front().grasp;
        rec.failure = ClassifyClutterFailure(s);
        if (rec.failure != ClutterFailure::kNone && params.keep_failure_frames) {
          rec.frame = std::make_shared<const RenderedFrame>(s.frame);
        }
        rr.steps.push_back(rec);
        ++rr.grasps;
        if (s.success()) {
          ++rr.successes;
          rr.removed += static_cast<int>(s.lifted.size());
          failures_in_a_row = 0;
        } else {
          ++failures_in_a_row;
        }
        // The next scene: what stayed on the platform, where it is now.
        std::vector<ClutterObject> rest;
        const std::vector<ClutterObject> all = SceneObjects(*scene);
        for (int i = 0; i < scene->num_objects(); ++i) {
          const bool gone = std::count(s.lifted.begin(), s.lifted.end(), i) > 0 ||
                            std::count(s.fell_off.begin(), s.fell_off.end(), i) > 0;
          if (!gone) rest.push_back(all[i]);
        }
        scene = BuildSceneWithObjects(cell, rest, params.settle_s);
      }
      result.rounds.push_back(std::move(rr));
    }
  }
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace graspkit::sim
