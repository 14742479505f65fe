#pragma once
/// @file
/// Clutter removal in simulation, after VGN (Breyer et al. 2020, §V-B) and GIGA (Jiang et al.
/// 2021): K objects on the platform, "packed" (upright, side by side) or "pile" (dropped on top of
/// each other); each step renders the overhead camera, asks a planner for ranked grasps, executes
/// the best (close and lift, RunGraspTrial), and removes the object that came up; a round ends when
/// the table is clear, after two failures in a row, when the planner finds no grasp, or at the step
/// limit. Reported: grasp success rate, percent cleared and planning time per grasp.
///
/// One step (ClutterStep) is what `graspkit demo` runs once. Part of graspkit::benchmarks; no
/// printing. The detector's planner (the whole pipeline) is in clutter_pipeline.h.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>

#include "graspkit/core/grasp.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/core/jaw_clearance.h"
#include "graspkit/sim/depth_noise.h"
#include "graspkit/sim/grasp_trial.h"
#include "graspkit/sim/renderer.h"
#include "graspkit/sim/scene.h"

namespace graspkit::sim {

/// How a round's objects are laid out.
enum class ClutterSceneType {
  /// Upright (each object's resting pose, objects.h) side by side, footprints at least
  /// ClutterParams::packed_gap_m apart, random yaw, centres uniform in the packed area.
  kPacked,
  /// Dropped one after another from above the pile with a random orientation into a small area
  /// (ClutterParams::pile_half_range_m) and left to settle. VGN drops them into a box that is
  /// then removed; here there is no box, the area is small instead.
  kPile,
};
/// "packed", "pile".
const char* ToString(ClutterSceneType type);
/// The inverse of ToString. @throws std::invalid_argument "unknown scene type 'x' (expected packed or pile)".
ClutterSceneType ParseClutterSceneType(const std::string& name);

/// The built-in objects (BuiltinObjectNames order) whose narrower footprint extent is below
/// `max_opening_m` less 1 cm: the ones a gripper of that opening can close across.
std::vector<std::string> ClutterObjectNames(double max_opening_m = GripperParams{}.max_opening_m);

/// Settings of a clutter-removal benchmark.
struct ClutterParams {
  ClutterSceneType scene_type = ClutterSceneType::kPacked;
  /// The pool each round draws its objects from (distinct; MJCF names are unique in a scene).
  /// @pre not empty, built-in names, no repeats.
  std::vector<std::string> objects = ClutterObjectNames();
  int objects_per_scene = 5;  ///< K. @pre 1 ≤ K ≤ objects.size(), and a packed layout of K fits.
  int rounds = 10;            ///< @pre ≥ 1.
  /// Round r's objects and layout depend on (seed, r) only, so every planner sees the same rounds.
  std::uint32_t seed = 1;
  int max_steps = 0;                 ///< Step limit of a round; 0: 2K. @pre ≥ 0.
  int max_consecutive_failures = 2;  ///< The round ends after this many failed grasps in a row. @pre ≥ 1.
  /// Packed: object centres uniform in ±this (x, y in the platform frame P), metres. @pre > 0, inside the platform.
  Eigen::Vector2d packed_half_range_m{0.15, 0.12};
  double packed_gap_m = 0.02;  ///< Packed: least gap between two footprints (rotated boxes), metres. @pre ≥ 0.
  double pile_half_range_m = 0.05;  ///< Pile: drop points uniform in ±this about the centre, metres. @pre ≥ 0.
  double pile_drop_gap_m = 0.02;    ///< Pile: the object's bounding sphere starts this far above the pile. @pre ≥ 0.
  double pile_settle_s = 0.6;       ///< Pile: each drop settles this long. @pre > 0.
  double settle_s = 0.3;            ///< Every (re)built scene settles this long before the camera looks. @pre ≥ 0.
  SceneParams scene;                ///< The cell; its `objects` are replaced.
  GraspTrialParams trial;           ///< `lift` is forced on; success_lift_m decides "lifted".
  /// The camera's errors (depth_noise.h) on every frame a planner sees, drawn from (seed, round,
  /// step) so that every planner sees the same noise on the same round. Empty: the exact render.
  std::optional<DepthNoiseParams> depth_noise;
  /// Light and colours drawn per round from (seed, round): the top light's place and strength,
  /// the headlight, and the platform's colour, as synth draws them (DrawCellLooks; ClutterRoundCell).
  bool vary_looks = false;
  /// Keep the frame of every failed grasp (ClutterStepRecord::frame) for a contact sheet.
  bool keep_failure_frames = false;
  /// Check each planner's ranked grasps for room for the jaws in the frame's depth (as the camera
  /// gives it, noise included; CheckClutterJaws) and execute the first that is clear; the oracle
  /// then offers alternatives per object (MakeOracleClutterPlanner). Off until measured (issue 28).
  bool jaw_check = false;

  /// The step limit in force: max_steps, or 2K when 0.
  int step_limit() const { return max_steps > 0 ? max_steps : 2 * objects_per_scene; }
  /// @throws std::invalid_argument naming the first bad field, an unknown or repeated object, or a
  ///   K whose packed layout does not fit.
  void Validate() const;
};

/// An object of a round and where it is, X_BO (base frame B).
struct ClutterObject {
  std::string name;
  Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();
};

/// The cell of round `round`: `params.scene`, with its light and platform colour drawn from
/// (seed, round) by DrawCellLooks when `vary_looks`.
SceneParams ClutterRoundCell(const ClutterParams& params, int round);

/// Round `round`'s initial layout: the objects drawn from (seed, round) and, packed, their upright
/// placements (pile layouts need the physics: BuildClutterScene drops them).
/// @throws std::invalid_argument as ClutterParams::Validate; DataError when no packed layout is
///   found in 200 attempts.
std::vector<ObjectPlacement> ClutterLayout(const ClutterParams& params, int round);

/// The round's scene, settled: packed as laid out, pile dropped object after object. Objects that
/// end below the platform top (fell off) are left out.
/// @throws as ClutterLayout and Scene.
std::unique_ptr<Scene> BuildClutterScene(const ClutterParams& params, int round);

/// A scene of `objects` at their poses (at rest), settled `settle_s`: how a scene is rebuilt after
/// an object is removed.
/// @pre every object is a built-in, its position above the platform.
/// @throws std::invalid_argument for an unknown object; as Scene.
std::unique_ptr<Scene> BuildSceneWithObjects(const SceneParams& cell, const std::vector<ClutterObject>& objects,
                                             double settle_s);

/// The objects of a scene and their poses now.
std::vector<ClutterObject> SceneObjects(const Scene& scene);

/// One grasp a planner proposes.
struct ClutterCandidate {
  /// The scene object under the grasp centre (the rendered segmentation), or −1: background.
  int object = -1;
  Grasp grasp;        ///< In the image; `score` ranks.
  GripperPose pose;   ///< X_BG, opening and depth, ready for RunGraspTrial.
};

/// What a planner proposes for one frame.
struct ClutterProposal {
  std::vector<ClutterCandidate> ranked;  ///< Best first; empty: no grasp.
  std::string failure;                   ///< Why there is none (empty otherwise).
  double planning_ms = 0.0;              ///< The planner's time for the frame (the pipeline's whole Run).
  /// What the jaw check did (ClutterParams::jaw_check): the candidates it skipped and why; empty
  /// without it, or when the best was clear.
  std::string jaw_note;
};

/// A grasp planner: the rendered frame of `scene` → ranked grasps with base-frame poses.
/// Throwing DataError counts as no grasp (with the message).
using ClutterPlanner = std::function<ClutterProposal(const Scene& scene, const RenderedFrame& frame)>;

/// The oracle: every object in view, grasped as OracleGrasp does (across its long axis at the
/// centre of mass, exact depth), ranked by the height of the centre of mass, highest first (the
/// top of a pile; on a packed table, the tallest object). With `alternatives` each object's
/// principal grasp is followed by the perpendicular one (closing along the long axis) and the
/// principal one shifted ±1.5 cm along the long axis, for the jaw check to choose from; the
/// first candidate is the same either way.
ClutterPlanner MakeOracleClutterPlanner(bool alternatives = false);

/// The jaw check's gripper for `scene` driven by `trial`: Scene's max opening, fingertip reach,
/// jaw width and finger thickness; the trial's opening margin and grasp depth; the fingertips'
/// floor where the ray through (u, v) meets the plane fingertip_clearance_m above the platform
/// top (∞ when the ray does not go down).
JawClearanceParams JawClearanceParamsFor(const Scene& scene, const GraspTrialParams& trial, double u, double v);

/// CheckJawClearance of `grasp` on the frame's depth with JawClearanceParamsFor.
/// @throws std::invalid_argument as CheckJawClearance.
JawClearance CheckClutterJaws(const Scene& scene, const RenderedFrame& frame, const Grasp& grasp,
                              const GraspTrialParams& trial);

/// The proposal with its first candidate whose jaws are clear (CheckClutterJaws) moved to the
/// front, the others kept in order behind it; `jaw_note` names the candidates skipped before it
/// ("jaw check skipped 2: mug (the +x jaw lands on ...); ..."). When none is clear the order
/// stays (the best is executed anyway: the check can be wrong, and giving up ends the round) and
/// the note says so. Its time is added to planning_ms.
ClutterProposal CheckProposalJaws(ClutterProposal proposal, const Scene& scene, const RenderedFrame& frame,
                                  const GraspTrialParams& trial);

/// `planner` followed by CheckProposalJaws.
ClutterPlanner WithJawCheck(ClutterPlanner planner, const GraspTrialParams& trial);

/// One step's record.
struct ClutterStepResult {
  RenderedFrame frame;        ///< What the camera saw.
  ClutterProposal proposal;
  bool executed = false;      ///< Whether ranked[0] was run.
  int target = -1;            ///< ranked[0]'s object (−1: background).
  GraspTrialResult trial;     ///< The execution (when executed).
  std::vector<int> lifted;    ///< Objects whose centre of mass ended ≥ success_lift_m higher.
  std::vector<int> fell_off;  ///< Objects that ended below the platform top.
  std::vector<int> displaced;  ///< Objects that stayed but moved ≥ 2 cm across the table.
  bool success() const { return !lifted.empty(); }
};

/// What the camera does to a rendered frame before a planner sees it (the sensor's errors).
using ClutterCamera = std::function<void(RenderedFrame& frame)>;

/// One step: render the scene, pass the frame through `camera` (when set), plan, execute the best
/// grasp (close and lift), find what came up. The scene is left as the execution ends (the arm
/// holding what it lifted).
/// @throws std::invalid_argument for a scene without objects or bad trial parameters; DataError as
///   Renderer; the planner's other exceptions pass through.
ClutterStepResult ClutterStep(Scene& scene, const ClutterPlanner& planner, const GraspTrialParams& trial,
                              const TrialObserver& observer = {}, const ClutterCamera& camera = {});

/// Why a round ended.
enum class ClutterStop { kCleared, kFailures, kStepLimit, kNoGrasp };

/// Why an executed grasp lifted nothing.
enum class ClutterFailure {
  kNone,         ///< It lifted something.
  kMissed,       ///< The jaws closed on nothing (or the grasp centre lay on no object) and nothing moved.
  kSlipped,      ///< The object came up and fell out during the lift or the hold.
  kCollided,     ///< The gripper pushed objects aside (≥ 2 cm) or off the table instead of lifting one.
  kUnreachable,  ///< No IK solution or straight descent: the arm never reached the grasp.
};
/// "none", "missed", "slipped", "collided", "unreachable".
const char* ToString(ClutterFailure failure);
/// The failure of an executed step: from the trial's outcome and what moved.
ClutterFailure ClassifyClutterFailure(const ClutterStepResult& step);
/// "cleared", "failures", "step_limit", "no_grasp".
const char* ToString(ClutterStop stop);

/// One step of a round, as recorded.
struct ClutterStepRecord {
  int step = 0;
  bool executed = false;
  std::string target;               ///< The targeted object's name, empty for background.
  std::vector<std::string> lifted;  ///< Names.
  std::vector<std::string> fell_off;
  TrialOutcome outcome = TrialOutcome::kMissed;  ///< RunGraspTrial's, for the target.
  std::string message;
  double planning_ms = 0.0;
  double peak_abs_mz_nm = 0.0;  ///< Platform Z torque from the start of closing.
  ClutterFailure failure = ClutterFailure::kNone;  ///< Executed and lifted nothing: why.
  Grasp grasp;  ///< The executed grasp in the image.
  /// With ClutterParams::keep_failure_frames: what the planner saw before a failed grasp.
  std::shared_ptr<const RenderedFrame> frame;
};

/// One round of one planner.
struct ClutterRound {
  int round = 0;
  std::string variant;
  std::vector<std::string> objects;  ///< On the table at the start (after the pile settled).
  std::vector<ClutterStepRecord> steps;
  int grasps = 0;     ///< Executed grasps.
  int successes = 0;  ///< Of them, the ones that lifted an object.
  int removed = 0;    ///< Objects lifted off the table.
  ClutterStop stop = ClutterStop::kCleared;
};

/// A planner's totals over the rounds.
struct ClutterSummary {
  int rounds = 0, grasps = 0, successes = 0, objects = 0, removed = 0;
  double planning_ms_total = 0.0;
  int planning_calls = 0;
  double success_rate() const { return grasps ? static_cast<double>(successes) / grasps : 0.0; }
  double percent_cleared() const { return objects ? 100.0 * removed / objects : 0.0; }
  double ms_per_grasp() const { return planning_calls ? planning_ms_total / planning_calls : 0.0; }
  std::map<ClutterFailure, int> failures;  ///< Failed grasps by reason.
};

/// A 95 % interval of a proportion.
struct ProportionInterval {
  double low = 0.0, high = 0.0;
};
/// Wilson's score interval (Wilson 1927; Brown, Cai & DasGupta 2001 recommend it for small n) for
/// `successes` of `trials` at z = 1.96; [0, 1] for no trials.
/// @throws std::invalid_argument unless 0 ≤ successes ≤ trials.
ProportionInterval WilsonInterval(int successes, int trials, double z = 1.959963984540054);

/// The whole benchmark.
struct ClutterResult {
  std::vector<std::string> variants;  ///< The planners' names, in order.
  std::vector<ClutterRound> rounds;   ///< Per variant, per round.
  double wall_time_s = 0.0;
  ClutterSummary Summarize(const std::string& variant) const;
};

/// The planners `sim clutter --variants` names, comma-separated, repeats dropped: "oracle",
/// "stage1" (the pipeline's top-ranked grasp), "fused" (the pipeline's per-object grasps),
/// "refined" (fused, then refined on the object's mask).
/// @throws std::invalid_argument for an unknown one ("unknown variant 'x' (expected oracle, stage1,
///   fused or refined)") or an empty list.
std::vector<std::string> ParseClutterVariants(const std::string& csv);

/// Runs every round with every planner (in the map's order of `variants`): each round starts from
/// BuildClutterScene(params, r), so all planners see the same rounds.
/// @pre every name of `variants` is a key of `planners`.
/// @throws std::invalid_argument as ClutterParams::Validate or for a missing planner.
ClutterResult RunClutter(const ClutterParams& params, const std::vector<std::string>& variants,
                         const std::map<std::string, ClutterPlanner>& planners);

/// The summary table of `graspkit sim clutter`: per variant grasps, success rate, percent cleared,
/// planning ms per grasp, and how the rounds ended.
std::string FormatClutterReport(const ClutterParams& params, const ClutterResult& result);

/// {"scenes", "rounds", "objects_per_scene", "seed", "max_steps",
///  "depth_noise", "vary_looks", "skipped": [{"object", "reason"}] (the object set's),
///  "variants": {name: {"grasps", "successes", "success_rate", "success_rate_ci95": [lo, hi],
///  "percent_cleared", "percent_cleared_ci95": [lo, hi], "ms_per_grasp", "objects", "removed",
///  "failure_counts": {reason: n}, "failures": [{"round", "step", "object", "reason", "message"}]}},
///  "per_round": [{"variant", "round", "objects", "grasps", "successes", "removed", "stop",
///  "steps": [...]}], "wall_time_s"}, and "jaw_check": true when it was on. Intervals are
///  Wilson's (95 %); percent cleared's counts every placed object as one trial.
nlohmann::json ClutterJson(const ClutterParams& params, const ClutterResult& result);

/// A contact sheet of the failed grasps (those with a kept frame, ClutterParams::keep_failure_frames):
/// one tile a failure, the frame at half size with the executed grasp drawn and a caption
/// "VARIANT r3 s1 OBJECT: reason"; `columns` tiles a row; one white tile saying so when there is
/// none. BGR.
cv::Mat ClutterFailureSheet(const ClutterResult& result, int columns = 4);

}  // namespace graspkit::sim
