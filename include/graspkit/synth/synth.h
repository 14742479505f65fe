#pragma once
/// @file
/// Synthetic training scenes with simulation-verified grasp labels (issue 13, item 1): random
/// scenes of the built-in objects in the MuJoCo cell, rendered RGB-D with instance masks and
/// object boxes, and antipodal grasp candidates on each object's mask, each one executed by a
/// simulated close-and-lift in a fresh copy of the scene (the machinery of `sim trials`).
/// Successes are the positive labels, failures the negatives, written in Cornell's flat layout
/// (graspkit/data/cornell.h) so that every graspkit command reads the folder.
///
/// With the high-fidelity cell (`scene.fidelity` = SceneFidelity::kHighFidelity) the scenes hold
/// the objects' YCB models and the Menagerie UR5e + Robotiq 2F-85 execute the grasps; the
/// candidates come from the rendered masks all the same.
///
/// Determinism: scene i depends on (seed, i) and the parameters only, never on the number of
/// jobs or on the other scenes: the same parameters give the same bytes.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/core/camera.h"
#include "graspkit/core/grasp.h"
#include "graspkit/sim/depth_noise.h"
#include "graspkit/sim/grasp_trial.h"
#include "graspkit/sim/objects.h"
#include "graspkit/sim/renderer.h"
#include "graspkit/sim/scene.h"

namespace graspkit::sim {

/// Scene ids are 4 digits in Cornell's names (pcdNNNN); Cornell's own run from 0100 to 1034.
inline constexpr int kSynthFirstId = 2000;
inline constexpr int kSynthLastId = 9999;

/// Everything that defines a synthetic set.
struct SynthParams {
  int scenes = 10;  ///< N. @pre in [1, kSynthLastId − first_id + 1].
  std::uint32_t seed = 1;
  /// The objects to draw from (built-in names). A scene holds each at most once while the list
  /// lasts; beyond that, repeats (named NAME_n2, NAME_n3, ...). @pre not empty, every name built in;
  /// with the high-fidelity cell, each one with a YCB model (HasHighFidelityModel) and listed once.
  std::vector<std::string> objects = BuiltinObjectNames();
  /// K: a scene holds 1..K objects, uniformly. @pre in [1, SynthMaxObjectsThatFit(*this)], which
  /// with the high-fidelity cell is at most objects.size() (a YCB model is placed once a scene).
  int max_objects = 3;
  /// M: at most this many grasp candidates an object are executed and labelled. @pre in [1, 50].
  int max_candidates = 6;
  int jobs = 1;                  ///< Scenes generated at once, one thread each. @pre in [1, 256].
  int first_id = kSynthFirstId;  ///< Scene i is pcd<first_id + i>. @pre in [kSynthFirstId, kSynthLastId].
  /// Shard K of N (a Slurm job array's task): RunSynth makes only the scenes of
  /// SynthShardRange(scenes, shard, shards), each as the unsharded run makes it, so the N folders
  /// together hold the unsharded run's files byte for byte. @pre 1 ≤ shard ≤ shards ≤ scenes.
  int shard = 1;
  int shards = 1;  ///< N. @pre ≥ 1.

  // Placement.
  /// Every object's footprint (the rectangle around its geoms seen from above) lies inside this
  /// rectangle around the platform's centre, metres. @pre > 0, inside the platform.
  Eigen::Vector2d area_half_m{0.24, 0.19};
  double clearance_m = 0.01;  ///< Least gap between two footprints, metres. @pre ≥ 0.
  double settle_s = 0.3;      ///< The objects settle this long before the render. @pre ≥ 0.

  // Variation, uniform in ± these around the cell's camera (SceneParams::camera_offset_m,
  // camera_height_m, camera_rpy_rad).
  double camera_shift_m = 0.02;  ///< x, y and height. @pre in [0, 0.1].
  double camera_tilt_deg = 3.0;  ///< Roll, pitch and yaw. @pre in [0, 10].
  bool vary_colours = true;      ///< Object and platform colours, and the lighting.
  /// The camera's errors (depth_noise.h) on the written depth, drawn from (seed, scene): the
  /// benchmark's sensor. The grasps are planned from the noisy depth and verified all the same.
  std::optional<DepthNoiseParams> depth_noise;

  // Labels.
  /// A label's opening w is the object's local width on the mask plus this. @pre in [0, 0.05].
  double opening_margin_m = 0.01;
  /// Narrower parts are not grasped (a screwdriver's tip, a wire). @pre in [0, 0.05].
  double min_width_m = 0.004;

  /// The cell. Its objects, camera pose, colours and lighting are drawn per scene. Primitive, or
  /// high fidelity with `asset_dir` (shared/assets/mujoco): then objects are placed by their YCB
  /// meshes' footprints and the colours drawn for the primitives go unused.
  SceneParams scene;
  /// How each candidate is executed (`lift` is forced on).
  GraspTrialParams trial;

  /// @throws std::invalid_argument naming the first bad field or unknown object (the message
  ///   lists the built-in objects), an object without a YCB model in the high-fidelity cell (the
  ///   message lists those with one), or a K that does not fit.
  /// @throws DataError when the high-fidelity cell's assets cannot be loaded (names the path).
  void Validate() const;
};

/// The scene indices [first, last) of shard `shard` of `shards` over `scenes` scenes: contiguous
/// blocks, sizes differing by at most one, disjoint, covering [0, scenes).
/// @throws std::invalid_argument unless 1 ≤ shard ≤ shards ≤ scenes.
std::pair<int, int> SynthShardRange(int scenes, int shard, int shards);

/// "K/N" as a user writes it (`synth --shard 3/8`) → {K, N}; with `scenes` > 0, also checked
/// against them (SynthShardRange).
/// @throws std::invalid_argument naming the text unless it is K/N with 1 ≤ K ≤ N (≤ scenes).
std::pair<int, int> ParseSynthShard(const std::string& text, int scenes = 0);

/// The largest K for which the K largest footprints of `params.objects` (repeats included)
/// can be placed in `area_half_m` with `clearance_m` between them by the placement sampler;
/// at most 254 (the mask's labels), and with the high-fidelity cell at most objects.size(), the
/// footprints being the YCB meshes'. Ignores `params.max_objects`.
/// @throws std::invalid_argument for an unknown object or an empty list; DataError when a YCB
///   model cannot be loaded.
int SynthMaxObjectsThatFit(const SynthParams& params);

/// The rotated rectangle around an object's mask (OpenCV's minAreaRect), image pixels.
/// Convention of graspkit::Grasp: θ is the direction of side w against the image x axis,
/// counter-clockwise on screen, in [−π/2, π/2); here w is the long side.
struct MaskBox {
  double x = 0.0, y = 0.0;  ///< Centre, px.
  double w = 0.0, h = 0.0;  ///< Long and short side, px.
  double theta = 0.0;       ///< Radians.
};

/// One object of a synthetic scene.
struct SynthObject {
  int label = 0;     ///< Its value in the mask: object k of the scene is k + 1.
  std::string name;  ///< The built-in object ("banana", its YCB model in high fidelity), repeats included.
  MaskBox box;       ///< Around its mask; all zero when it is not seen.
  long area_px = 0;  ///< Pixels of its mask.
};

/// One executed grasp candidate.
struct SynthCandidate {
  int object = 0;  ///< Index into SynthScene::objects.
  /// The image grasp as written (Cornell corners at 0.01 px), which is what was executed.
  Grasp grasp;
  TrialOutcome outcome = TrialOutcome::kMissed;
  std::string message;   ///< Why it failed; empty on success.
  double width_m = 0.0;  ///< The object's local width under the grasp, from the mask and depth.
};

/// A generated scene in memory.
struct SynthScene {
  int index = 0;
  int id = 0;         ///< pcd<id>
  SceneParams scene;  ///< The cell exactly as built (objects, camera, colours, lighting).
  RenderedFrame frame;
  CameraIntrinsics camera;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  std::vector<SynthObject> objects;
  /// Executed candidates, object by object. Successes are the positives, kMissed and kDropped
  /// the negatives; kUnreachable ones (an arm limit, not a grasp) are kept here but written to
  /// neither file.
  std::vector<SynthCandidate> candidates;
  int drawn_objects = 0;  ///< Drawn for the scene; those that found no free place were left out.
  int no_depth = 0;       ///< Candidates left out because the depth camera saw nothing there.
  double wall_s = 0.0;

  std::vector<Grasp> positives() const;
  std::vector<Grasp> negatives() const;
};

/// The cell of scene `index` (objects with their placements and colours, the camera pose, the
/// lighting), from (seed, index) and the parameters only.
/// @throws std::invalid_argument as SynthParams::Validate, or for an index outside [0, scenes).
SceneParams SynthSceneParams(const SynthParams& params, int index);

/// Builds, settles and renders scene `index`, finds the grasp candidates on each object's mask
/// and executes each in a freshly built and settled copy of the scene.
/// @throws std::invalid_argument as SynthSceneParams; DataError from MuJoCo or EGL.
SynthScene GenerateSynthScene(const SynthParams& params, int index);

/// The name of scene id `id`: "pcd2000".
std::string SynthSampleName(int id);

/// Writes the scene into `dir` (which must exist): NAMEd.tiff (float32 metres), NAMEmask.png
/// (8-bit, 0 background, k + 1 object k, the robot 0), NAMEcpos.txt, NAMEcneg.txt,
/// NAMEboxes.json (`{"objects": [{"label", "name", "box": {"x", "y", "w", "h", "theta_deg"},
/// "area_px"}]}`), NAMEcamera.json, NAMEX_BC.json and, last, NAMEr.png, each atomically, so a
/// scene cut short has no r.png and Cornell's reader skips it.
/// @returns the paths written, in that order.
/// @throws DataError naming a file that cannot be written.
std::vector<std::filesystem::path> WriteSynthScene(const std::filesystem::path& dir, const SynthScene& scene);

/// Successes out of executed candidates.
struct SynthTally {
  int candidates = 0;  ///< Executed and labelled (unreachable ones not counted).
  int positive = 0;
};

/// What a run made.
struct SynthSummary {
  int scenes = 0;           ///< Made by this run (this shard's).
  int objects = 0;          ///< Placed, over all scenes.
  int dropped_objects = 0;  ///< Drawn but left out for want of a free place.
  int positive = 0, negative = 0;
  int unreachable = 0, no_depth = 0;             ///< Candidates left out of the labels.
  std::map<std::string, SynthTally> per_object;  ///< By built-in name.
  double wall_s = 0.0;                           ///< The whole run.
  int first_id = 0, last_id = 0;  ///< This run's (this shard's) first and last scene id.

  double scenes_per_s() const { return wall_s > 0 ? scenes / wall_s : 0.0; }
  /// positive / (positive + negative); 0 with none.
  double success_rate() const;
};

/// After each finished scene (from a worker thread, one call at a time).
using SynthProgress = std::function<void(int done, int total, const SynthSummary& so_far)>;

/// Generates and writes every scene, `params.jobs` at a time, each scene on one thread with its
/// own MuJoCo model, data and rendering context.
/// @pre `dir` is an empty folder or does not exist (it is created): nothing is ever overwritten.
/// @throws std::invalid_argument as SynthParams::Validate; DataError when `dir` is not an empty
///   folder, or from a scene (the message names it; the scenes finished before stay written).
SynthSummary RunSynth(const SynthParams& params, const std::filesystem::path& dir,
                      const SynthProgress& progress = {});

/// The objects of `spec` for synth in `cell`: with an object set, CellObjectNames; else
/// ObjectNamesFromSpec, and in the high-fidelity cell only those with a YCB model, "all" meaning those.
/// @throws std::invalid_argument for an unknown name, or one without a YCB model in the
///   high-fidelity cell ("mouse has no YCB model (those with one: screwdriver, ...)").
std::vector<std::string> SynthObjectsFromSpec(const std::string& spec, const SceneParams& cell);

/// K for `params` as a user asks for `requested` (`explicit_k`: asked, not the default) of the
/// objects `spec`: with model files (the high-fidelity cell) the default shrinks to the list.
/// @throws std::invalid_argument "at most 3 objects of 'all' fit on the platform with 1 cm between
///   them (...)" when K does not fit (SynthMaxObjectsThatFit).
int SynthMaxObjects(const SynthParams& params, int requested, bool explicit_k, const std::string& spec);

/// The progress line after `done` of `total` scenes: a bar, scenes, grasps lifted, rate, eta.
std::string FormatSynthProgress(int done, int total, const SynthSummary& so_far);

/// `graspkit synth --json`: {"out", "scenes", "first", "last", "shard": "K/N", "seed", "jobs", "objects",
/// "dropped_objects", "positive", "negative", "success_rate", "left_out": {"unreachable",
/// "no_depth"}, "per_object": {name: {"candidates", "positive"}}, "skipped": [{"object", "reason"}]
/// (the object set's), "wall_s", "scenes_per_s"}.
nlohmann::json SynthSummaryJson(const SynthParams& params, const std::filesystem::path& out, const SynthSummary& s);

/// The summary `graspkit synth` prints.
std::string FormatSynthSummary(const SynthParams& params, const std::filesystem::path& out, const SynthSummary& s);

}  // namespace graspkit::sim
