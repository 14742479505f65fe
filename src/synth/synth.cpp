#include "graspkit/synth/synth.h"

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/sim/layout.h"
#include "graspkit/sim_bridge/frame_image.h"
#include "graspkit/vision/image_io.h"
#include "synth_labels.h"

namespace graspkit::sim {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;
using synth_labels::LabelImage;
using synth_labels::LabelObject;
using synth_labels::LabelText;
using synth_labels::ObjectLabels;

// ------------------------------------------------------------------ random numbers

// A uniform double in [0, 1) from mt19937's output, which the standard fixes bit for bit
// (std::uniform_real_distribution and std::shuffle are implementation-defined).
class Rng {
 public:
  Rng(std::uint32_t seed, std::uint32_t index, std::uint32_t stream) {
    std::seed_seq seq{seed, index, stream, 0x53594e54u /* "SYNT" */};
    g_.seed(seq);
  }
  double Uniform01() { return (static_cast<double>(g_()) + 0.5) / 4294967296.0; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  double Symmetric(double half) { return Uniform(-half, half); }
  int Index(int n) { return std::min(n - 1, static_cast<int>(Uniform01() * n)); }

 private:
  std::mt19937 g_;
};

// Separate streams, so that one draw's count never shifts another's.
enum Stream : std::uint32_t { kObjects = 1, kPlacement = 2, kLooks = 3, kFitCheck = 4 };

// ------------------------------------------------------------------ footprints

// The footprint of object `name`'s YCB model: the extent of its mesh geoms in its frame O, from
// the compiled high-fidelity scene (the scans keep their own origins, so the built-in twin's
// footprint does not fit). Built once per model and folder in the process.
Footprint YcbFootprint(const fs::path& asset_dir, const std::string& name) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, std::string>, Footprint> cache;
  std::lock_guard<std::mutex> lock(mutex);
  const auto key = std::make_pair(asset_dir.string(), name);
  if (const auto it = cache.find(key); it != cache.end()) return it->second;
  SceneParams cell;
  cell.fidelity = SceneFidelity::kHighFidelity;
  cell.asset_dir = asset_dir;
  ObjectPlacement o;
  o.model = BuiltinObject(name);
  cell.objects = {o};
  const Scene scene(cell);
  std::vector<cv::Point2f> points;
  for (const Vector3d& p_O : scene.ObjectMeshVertices(0)) {
    points.emplace_back(static_cast<float>(p_O.x()), static_cast<float>(p_O.y()));
  }
  GRASPKIT_CHECK_DATA(points.size() >= 3, "the YCB model of ", name, " in ", asset_dir.string(),
                      " has no mesh");
  // The scans lie at an angle in their frames: the least rectangle, not the axis-aligned one.
  const cv::RotatedRect r = cv::minAreaRect(points);
  Footprint f;
  f.centre_O = Vector2d(r.center.x, r.center.y);
  f.half_m = Vector2d(r.size.width, r.size.height) / 2;
  f.yaw_O = DegToRad(r.angle);
  return cache.emplace(key, f).first->second;
}

bool HighFidelity(const SynthParams& p) { return p.scene.fidelity == SceneFidelity::kHighFidelity; }

// The footprint synth places object `name` by: its YCB model's in the high-fidelity cell.
Footprint FootprintFor(const SynthParams& p, const std::string& name) {
  if (const ObjectModel* m = p.scene.object_set.Find(name)) return FootprintOf(*m);
  return HighFidelity(p) ? YcbFootprint(p.scene.asset_dir, name) : FootprintOf(BuiltinObject(name));
}

constexpr int kPlacementTries = 2000;

// The footprints one after the other by the layout's one gap rule (graspkit/sim/layout.h), each at
// the first of `kPlacementTries` random poses inside the area and clear of those placed; nullopt
// for one that found no place.
std::vector<std::optional<PlanarPose>> PlaceFootprints(const std::vector<Footprint>& fs, const Vector2d& area_half,
                                                       double clearance, Rng& rng) {
  PackParams pack;
  pack.area_half_m = area_half;
  pack.gap_m = clearance;
  pack.tries_per_object = kPlacementTries;
  return PackFootprints(fs, pack, [&] {
    PlanarPose p;
    p.x_m = rng.Symmetric(area_half.x());
    p.y_m = rng.Symmetric(area_half.y());
    p.yaw_rad = rng.Symmetric(kPi);
    return p;
  });
}

// ------------------------------------------------------------------ drawing a scene

// n object names in draw order: distinct while the list lasts, then repeats.
std::vector<std::string> DrawNames(const std::vector<std::string>& objects, int n, Rng& rng) {
  std::vector<std::string> pool = objects;
  // Fisher-Yates with our own uniform draws.
  for (int i = static_cast<int>(pool.size()) - 1; i > 0; --i) std::swap(pool[i], pool[rng.Index(i + 1)]);
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) {
    names.push_back(i < static_cast<int>(pool.size()) ? pool[i]
                                                      : objects[rng.Index(static_cast<int>(objects.size()))]);
  }
  return names;
}

std::array<double, 4> Mix(const std::array<double, 4>& a, const Vector3d& b, double t) {
  return {a[0] + t * (b.x() - a[0]), a[1] + t * (b.y() - a[1]), a[2] + t * (b.z() - a[2]), a[3]};
}

// Each distinct colour of the object moved towards a random one.
void VaryColours(ObjectModel& m, Rng& rng) {
  std::map<std::array<double, 4>, std::array<double, 4>> recolour;
  for (PrimitiveGeom& g : m.geoms) {
    auto it = recolour.find(g.rgba);
    if (it == recolour.end()) {
      // One draw a statement (a call's arguments are evaluated in no fixed order): blue, green,
      // red is the order GCC gave the scenes made so far.
      const double blue = rng.Uniform01(), green = rng.Uniform01(), red = rng.Uniform01();
      const Vector3d target(red, green, blue);
      it = recolour.emplace(g.rgba, Mix(g.rgba, target, rng.Uniform(0.2, 0.9))).first;
    }
    g.rgba = it->second;
  }
}

// Footprints by decreasing area, ties by name: the order objects are placed in.
std::vector<int> LargestFirst(const std::vector<Footprint>& fs, const std::vector<std::string>& names) {
  std::vector<int> order(fs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (fs[a].area() != fs[b].area()) return fs[a].area() > fs[b].area();
    return names[a] < names[b];
  });
  return order;
}

}  // namespace

// ------------------------------------------------------------------ public

void SynthParams::Validate() const {
  GRASPKIT_CHECK_ARG(first_id >= kSynthFirstId && first_id <= kSynthLastId, "first id must be in [",
                     kSynthFirstId, ", ", kSynthLastId, "] (Cornell's own ids are 0100-1034), got ",
                     first_id);
  GRASPKIT_CHECK_ARG(scenes >= 1 && scenes <= kSynthLastId - first_id + 1,
                     "the number of scenes must be in [1, ", kSynthLastId - first_id + 1, "] (ids pcd",
                     first_id, "..pcd", kSynthLastId, "), got ", scenes);
  SynthShardRange(scenes, shard, shards);
  GRASPKIT_CHECK_ARG(!objects.empty(), "synth needs at least one object");
  for (const std::string& o : objects) CellObject(scene, o);  // names the unknown one and the choices
  GRASPKIT_CHECK_ARG(max_candidates >= 1 && max_candidates <= 50,
                     "grasp candidates an object must be in [1, 50], got ", max_candidates);
  GRASPKIT_CHECK_ARG(jobs >= 1 && jobs <= 256, "jobs must be in [1, 256], got ", jobs);
  GRASPKIT_CHECK_ARG(area_half_m.allFinite() && area_half_m.minCoeff() > 0 &&
                         area_half_m.x() <= scene.platform.half_size_m.x() &&
                         area_half_m.y() <= scene.platform.half_size_m.y(),
                     "the placement area must be > 0 and inside the platform, got half sizes (",
                     area_half_m.x(), ", ", area_half_m.y(), ") m");
  GRASPKIT_CHECK_ARG(std::isfinite(clearance_m) && clearance_m >= 0, "clearance must be >= 0, got ",
                     clearance_m);
  GRASPKIT_CHECK_ARG(std::isfinite(settle_s) && settle_s >= 0, "settle time must be >= 0, got ", settle_s);
  GRASPKIT_CHECK_ARG(std::isfinite(camera_shift_m) && camera_shift_m >= 0 && camera_shift_m <= 0.1,
                     "camera shift must be in [0, 0.1] m, got ", camera_shift_m);
  GRASPKIT_CHECK_ARG(std::isfinite(camera_tilt_deg) && camera_tilt_deg >= 0 && camera_tilt_deg <= 10,
                     "camera tilt must be in [0, 10] degrees, got ", camera_tilt_deg);
  GRASPKIT_CHECK_ARG(std::isfinite(opening_margin_m) && opening_margin_m >= 0 && opening_margin_m <= 0.05,
                     "opening margin must be in [0, 0.05] m, got ", opening_margin_m);
  GRASPKIT_CHECK_ARG(std::isfinite(min_width_m) && min_width_m >= 0 && min_width_m <= 0.05,
                     "least width must be in [0, 0.05] m, got ", min_width_m);
  if (HighFidelity(*this) && scene.object_set.empty()) {
    std::string with_model;
    for (const std::string& o : BuiltinObjectNames())
      if (HasHighFidelityModel(o)) with_model += (with_model.empty() ? "" : ", ") + o;
    for (const std::string& o : objects) {
      GRASPKIT_CHECK_ARG(HasHighFidelityModel(o), "object '", o,
                         "' has no YCB model for the high-fidelity scene (those with one: ", with_model, ")");
    }
  }
  if (HighFidelity(*this)) {
    std::set<std::string> seen;
    for (const std::string& o : objects) {
      GRASPKIT_CHECK_ARG(seen.insert(o).second, "object '", o,
                         "' is listed twice (a model file is placed at most once a scene)");
    }
  }
  scene.Validate();
  trial.Validate();
  if (depth_noise) depth_noise->Validate();
  GRASPKIT_CHECK_ARG(max_objects >= 1, "objects a scene must be >= 1, got ", max_objects);
  if (HighFidelity(*this)) {
    GRASPKIT_CHECK_ARG(max_objects <= static_cast<int>(objects.size()), "objects a scene must be at most ",
                       objects.size(), " with the YCB models (each placed at most once a scene), got ",
                       max_objects);
  }
  const int fit = SynthMaxObjectsThatFit(*this);
  GRASPKIT_CHECK_ARG(max_objects <= fit, "objects a scene must be at most ", fit, ", got ", max_objects,
                     ": no more of ", objects.size() == 1 ? objects[0] : std::string("these objects"),
                     " fit in the ", 2 * area_half_m.x(), " x ", 2 * area_half_m.y(),
                     " m placement area with ", clearance_m, " m between them");
}

std::pair<int, int> SynthShardRange(int scenes, int shard, int shards) {
  GRASPKIT_CHECK_ARG(shards >= 1 && shard >= 1 && shard <= shards, "shard must be K/N with 1 <= K <= N, got ", shard,
                     "/", shards);
  GRASPKIT_CHECK_ARG(shards <= scenes, "shard ", shard, "/", shards, ": more shards than the ", scenes, " scenes");
  // Block k holds [floor((k-1)·n/N), floor(k·n/N)): in 64 bits, n·N stays exact.
  const auto bound = [&](int k) { return static_cast<int>(static_cast<long long>(k) * scenes / shards); };
  return {bound(shard - 1), bound(shard)};
}

std::pair<int, int> ParseSynthShard(const std::string& text, int scenes) {
  const size_t slash = text.find('/');
  auto number = [&](const std::string& s) {
    GRASPKIT_CHECK_ARG(!s.empty() && s.size() <= 6 && s.find_first_not_of("0123456789") == std::string::npos,
                       "expected K/N (shard K of N, e.g. 3/8), got '", text, "'");
    return std::stoi(s);
  };
  GRASPKIT_CHECK_ARG(slash != std::string::npos, "expected K/N (shard K of N, e.g. 3/8), got '", text, "'");
  const int k = number(text.substr(0, slash)), n = number(text.substr(slash + 1));
  GRASPKIT_CHECK_ARG(n >= 1 && k >= 1 && k <= n, "expected K/N with 1 <= K <= N, got '", text, "'");
  if (scenes > 0) SynthShardRange(scenes, k, n);
  return {k, n};
}

int SynthMaxObjectsThatFit(const SynthParams& p) {
  GRASPKIT_CHECK_ARG(!p.objects.empty(), "synth needs at least one object");
  std::map<std::string, Footprint> footprint;
  for (const std::string& name : p.objects) {
    CellObject(p.scene, name);  // names an unknown one before any model is built
    if (!footprint.count(name)) footprint.emplace(name, FootprintFor(p, name));
  }
  // A YCB model appears once a scene (its MJCF names are its own).
  const int most = HighFidelity(p) ? static_cast<int>(p.objects.size()) : 254;
  // k fits when the sampler finds room for every object of at least 9 in 10 random scenes of k
  // objects drawn as synth draws them (largest placed first); a scene that finds none for one
  // leaves it out.
  constexpr int kDraws = 50, kMaxLabels = 254;
  int fits = 0;
  for (int k = 1; k <= std::min(kMaxLabels, most); ++k) {
    int ok = 0;
    for (int a = 0; a < kDraws; ++a) {
      Rng rng(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(k), kFitCheck);
      const std::vector<std::string> names = DrawNames(p.objects, k, rng);
      std::vector<Footprint> fs;
      for (const std::string& n : names) fs.push_back(footprint.at(n));
      std::vector<Footprint> ordered;
      for (int o : LargestFirst(fs, names)) ordered.push_back(fs[o]);
      const auto poses = PlaceFootprints(ordered, p.area_half_m, p.clearance_m, rng);
      ok += std::all_of(poses.begin(), poses.end(), [](const auto& q) { return q.has_value(); });
    }
    if (10 * ok < 9 * kDraws) break;
    fits = k;
  }
  return fits;
}

std::vector<Grasp> SynthScene::positives() const {
  std::vector<Grasp> out;
  for (const SynthCandidate& c : candidates)
    if (c.outcome == TrialOutcome::kSuccess) out.push_back(c.grasp);
  return out;
}

std::vector<Grasp> SynthScene::negatives() const {
  std::vector<Grasp> out;
  for (const SynthCandidate& c : candidates)
    if (c.outcome == TrialOutcome::kMissed || c.outcome == TrialOutcome::kDropped) out.push_back(c.grasp);
  return out;
}

double SynthSummary::success_rate() const {
  const int n = positive + negative;
  return n > 0 ? static_cast<double>(positive) / n : 0.0;
}

namespace {

// Scene `index` as drawn: the cell, and each placed object's built-in name (the cell's names
// carry a suffix on repeats).
struct DrawnScene {
  SceneParams cell;
  std::vector<std::string> names;
  int drawn = 0;
};

DrawnScene DrawScene(const SynthParams& p, int index) {
  GRASPKIT_CHECK_ARG(index >= 0 && index < p.scenes, "scene index ", index, " out of range [0, ", p.scenes,
                     ")");
  const auto i = static_cast<std::uint32_t>(index);
  DrawnScene out;
  SceneParams& cell = out.cell;
  cell = p.scene;
  cell.objects.clear();

  // The camera, colours and lights.
  Rng looks(p.seed, i, kLooks);
  // One draw a statement, in the order GCC gave the scenes made so far (it evaluates a call's
  // arguments right to left; the language fixes no order).
  const double shift_y = looks.Symmetric(p.camera_shift_m);
  const double shift_x = looks.Symmetric(p.camera_shift_m);
  cell.camera_offset_m += Vector2d(shift_x, shift_y);
  cell.camera_height_m += looks.Symmetric(p.camera_shift_m);
  const double tilt = DegToRad(p.camera_tilt_deg);
  const double yaw = looks.Symmetric(tilt), pitch = looks.Symmetric(tilt), roll = looks.Symmetric(tilt);
  cell.camera_rpy_rad += Vector3d(roll, pitch, yaw);
  if (p.vary_colours) DrawCellLooks(cell, [&looks](double lo, double hi) { return looks.Uniform(lo, hi); });

  // The objects, largest first onto free places.
  Rng draw(p.seed, i, kObjects);
  const std::vector<std::string> names = DrawNames(p.objects, 1 + draw.Index(p.max_objects), draw);
  std::vector<ObjectModel> models;
  std::vector<Footprint> fps;
  for (const std::string& n : names) {
    models.push_back(CellObject(p.scene, n));
    if (p.vary_colours) VaryColours(models.back(), looks);
    fps.push_back(HighFidelity(p) ? FootprintFor(p, n) : FootprintOf(models.back()));
  }
  const std::vector<int> order = LargestFirst(fps, names);
  std::vector<Footprint> ordered;
  for (int o : order) ordered.push_back(fps[o]);
  Rng place(p.seed, i, kPlacement);
  const auto poses = PlaceFootprints(ordered, p.area_half_m, p.clearance_m, place);
  std::map<std::string, int> copies;
  for (size_t j = 0; j < order.size(); ++j) {
    if (!poses[j]) continue;
    ObjectPlacement pl;
    pl.model = models[order[j]];
    const int copy = ++copies[pl.model.name];
    if (copy > 1) pl.model.name += "_n" + std::to_string(copy);
    pl.x_m = poses[j]->x_m;
    pl.y_m = poses[j]->y_m;
    pl.yaw_rad = poses[j]->yaw_rad;
    cell.objects.push_back(pl);
    out.names.push_back(names[order[j]]);
  }
  out.drawn = static_cast<int>(names.size());
  return out;
}

}  // namespace

SceneParams SynthSceneParams(const SynthParams& p, int index) {
  p.Validate();
  return DrawScene(p, index).cell;
}

namespace {

// GenerateSynthScene without checking the parameters again (RunSynth checks them once).
SynthScene Generate(const SynthParams& p, int index) {
  const auto wall0 = std::chrono::steady_clock::now();
  SynthScene out;
  out.index = index;
  out.id = p.first_id + index;
  const DrawnScene drawn = DrawScene(p, index);
  out.scene = drawn.cell;
  out.drawn_objects = drawn.drawn;
  const SceneParams& cell = out.scene;
  // Built and settled once; every grasp runs in an exact copy of that state (Scene::Clone), which
  // is what building and settling it again would give, without compiling the MJCF again.
  std::unique_ptr<Scene> settled = std::make_unique<Scene>(cell);
  settled->Settle(p.settle_s);
  const double max_opening_m = settled->max_opening_m();  // the cell's gripper: the 2F-85 opens 85 mm
  {
    Renderer renderer(*settled);
    out.frame = renderer.Render(*settled);
    out.camera = settled->camera();
    out.X_BC = settled->X_BC();
  }
  if (p.depth_noise) ApplyDepthNoise(out.frame, out.camera.fx, *p.depth_noise, p.seed, static_cast<std::uint32_t>(index));
  const LabelImage L(out.frame);
  GraspTrialParams trial = p.trial;
  trial.lift = true;
  for (int k = 0; k < static_cast<int>(cell.objects.size()); ++k) {
    ObjectLabels labels = LabelObject(p, cell, max_opening_m, L, k, drawn.names[k]);
    out.objects.push_back(labels.object);
    for (const auto& [g, width_m] : labels.grasps) {
      SynthCandidate c;
      c.object = k;
      c.grasp = g;
      c.width_m = width_m;
      GripperPose pose;
      try {
        pose = GraspToBase(g, out.frame.depth_view(), out.camera, out.X_BC);
      } catch (const DataError&) {
        ++out.no_depth;
        continue;
      }
      std::unique_ptr<Scene> scene = settled->Clone();  // every grasp from the rendered state
      const GraspTrialResult r = RunGraspTrial(*scene, k, pose, trial);
      c.outcome = r.outcome;
      c.message = r.message;
      out.candidates.push_back(c);
    }
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace

SynthScene GenerateSynthScene(const SynthParams& p, int index) {
  p.Validate();
  return Generate(p, index);
}

std::string SynthSampleName(int id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "pcd%04d", id);
  return buf;
}

std::vector<fs::path> WriteSynthScene(const fs::path& dir, const SynthScene& s) {
  const std::string name = SynthSampleName(s.id);
  cv::Mat mask = LabelImageOf(s.frame);
  mask.setTo(0, mask == 255);  // the robot is background here
  nlohmann::json objects = nlohmann::json::array();
  for (const SynthObject& o : s.objects) {
    objects.push_back({{"label", o.label},
                       {"name", o.name},
                       {"box",
                        {{"x", o.box.x},
                         {"y", o.box.y},
                         {"w", o.box.w},
                         {"h", o.box.h},
                         {"theta_deg", RadToDeg(o.box.theta)}}},
                       {"area_px", o.area_px}});
  }
  const nlohmann::json boxes = {{"objects", objects}};
  std::vector<fs::path> written;
  auto path = [&](const char* suffix) {
    written.push_back(dir / (name + suffix));
    return written.back();
  };
  WriteImageAtomic(path("d.tiff"), DepthImageOf(s.frame));
  WriteImageAtomic(path("mask.png"), mask);
  WriteFileAtomic(path("cpos.txt"), LabelText(s.positives()));
  WriteFileAtomic(path("cneg.txt"), LabelText(s.negatives()));
  WriteFileAtomic(path("boxes.json"), boxes.dump(2) + "\n");
  WriteFileAtomic(path("camera.json"), IntrinsicsToJson(s.camera).dump(2) + "\n");
  WriteFileAtomic(path("X_BC.json"), HandEyeToJson(s.X_BC).dump(2) + "\n");
  WriteImageAtomic(path("r.png"), BgrImageOf(s.frame));  // last: it makes the sample
  return written;
}

SynthSummary RunSynth(const SynthParams& params, const fs::path& dir, const SynthProgress& progress) {
  params.Validate();
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    GRASPKIT_CHECK_DATA(fs::is_directory(dir, ec), "cannot write the synthetic set into ", dir.string(),
                        ": it is not a folder");
    GRASPKIT_CHECK_DATA(fs::directory_iterator(dir, ec) == fs::directory_iterator(),
                        "cannot write the synthetic set into ", dir.string(),
                        ": the folder is not empty (synth writes only into a new or empty folder)");
  }
  PrepareOutputFolder("the synthetic set's folder", dir);

  const auto wall0 = std::chrono::steady_clock::now();
  SynthSummary summary;
  const auto [begin, end] = SynthShardRange(params.scenes, params.shard, params.shards);
  const int count = end - begin;
  summary.first_id = params.first_id + begin;
  summary.last_id = params.first_id + end - 1;
  std::mutex mutex;
  std::atomic<int> next{begin};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  int error_index = end;
  int done = 0;
  auto worker = [&] {
    for (int i; !failed && (i = next++) < end;) {
      try {
        SynthScene s = Generate(params, i);
        WriteSynthScene(dir, s);
        std::lock_guard<std::mutex> lock(mutex);
        ++summary.scenes;
        summary.objects += static_cast<int>(s.objects.size());
        summary.dropped_objects += s.drawn_objects - static_cast<int>(s.objects.size());
        summary.no_depth += s.no_depth;
        for (const SynthCandidate& c : s.candidates) {
          if (c.outcome == TrialOutcome::kUnreachable) {
            ++summary.unreachable;
            continue;
          }
          const bool ok = c.outcome == TrialOutcome::kSuccess;
          (ok ? summary.positive : summary.negative) += 1;
          SynthTally& t = summary.per_object[s.objects[c.object].name];
          ++t.candidates;
          t.positive += ok;
        }
        ++done;
        summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        if (progress) progress(done, count, summary);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        failed = true;
        // The error of the first scene that failed, whatever the threads' timing.
        if (i < error_index) {
          error_index = i;
          const std::string where = SynthSampleName(params.first_id + i) + ": ";
          if (dynamic_cast<const std::invalid_argument*>(&e)) {
            error = std::make_exception_ptr(std::invalid_argument(where + e.what()));
          } else {
            error = std::make_exception_ptr(DataError(where + e.what()));
          }
        }
      }
    }
  };
  const int threads = std::min(params.jobs, count);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return summary;
}

}  // namespace graspkit::sim
