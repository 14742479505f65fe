#pragma once
/// @file
/// Where the simulated grasps come from: the seam between the simulation and the grasp
/// detector (GPD's `Classifier::create` habit: one interface, one implementation a backend).
///
/// - The oracle knows the scene: it grasps across the object's principal axis of least inertia
///   at its centre of mass, and reads the depth there exactly as the depth camera would.
/// - The detector (SPEC §3-§4, stage 1 and the stage-2 fused angle) reads the rendered RGB-D
///   frame through a FrameDetector callback (the command line wraps graspkit::nets' detector in
///   it; the sim layer links no network).
///
/// Every source gives its grasps as image grasps (graspkit/core/grasp.h): the trial maps them
/// to the base frame through the camera module, like the real system.

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "graspkit/core/grasp.h"
#include "graspkit/sim/renderer.h"
#include "graspkit/sim/scene.h"

namespace graspkit::sim {

/// What a source may look at to grasp one object.
struct GraspQuery {
  const Scene* scene = nullptr;  ///< @pre not null.
  int object = 0;                ///< Index of the object to grasp in the scene.
  /// The overhead frame; set when the source needs_image(), else may be null.
  const RenderedFrame* frame = nullptr;
};

/// One grasp proposal in the image.
struct GraspCandidate {
  /// Which output of the source it is ("oracle"; the detector: "stage1", "fused", "refined").
  std::string variant;
  Grasp grasp;
  /// The depth Z at the grasp centre when the source knows it; otherwise the trial takes the
  /// robust depth from the frame (SPEC §2).
  std::optional<double> depth_m;
  /// Non-empty when this variant found no grasp (why); the trial counts it as missed and the
  /// other variants still run.
  std::string failure;
};

/// A grasp source.
class GraspSource {
 public:
  virtual ~GraspSource() = default;
  /// "oracle", "detector".
  virtual std::string name() const = 0;
  /// The variants every Propose call returns, in order.
  virtual std::vector<std::string> variants() const = 0;
  /// Whether Propose needs GraspQuery::frame.
  virtual bool needs_image() const = 0;
  /// One candidate for each variant.
  /// @throws std::invalid_argument for a bad query; DataError when the image holds no grasp.
  virtual std::vector<GraspCandidate> Propose(const GraspQuery& query) = 0;
};

/// The oracle's settings.
struct OracleParams {
  double opening_margin_m = 0.0;  ///< Added to the measured object width in the grasp's w. @pre ≥ 0.
  double angle_offset_rad = 0.0;  ///< Added to θ (the torque experiment's angle error).
  /// Turns the closing line about the vertical before the object is measured along it, radians
  /// (π/2: close along the long axis instead of across it). Unlike angle_offset_rad the opening
  /// follows. @pre finite.
  double closing_rotation_rad = 0.0;
  /// Moves the closing line this far from the centre of mass along the jaw direction (the long
  /// axis, turned with closing_rotation_rad), metres. @pre finite.
  double centre_shift_m = 0.0;
};

/// The oracle: centre of mass, principal axis, exact depth.
std::unique_ptr<GraspSource> MakeOracleGraspSource(const OracleParams& params = {});

/// The oracle's grasp of one object, without the interface.
/// @throws std::invalid_argument for an object index out of range.
/// @throws DataError when the object is not in the camera's view.
GraspCandidate OracleGrasp(const Scene& scene, int object, const OracleParams& params = {});

/// What a detector returns for one rendered frame: ranked image grasps (best first, `score`
/// set) from stage 1 alone, and the same grasps with the fused angle (eq 11) once stage 2
/// exists.
struct DetectorOutput {
  std::vector<Grasp> stage1;
  std::optional<std::vector<Grasp>> fused;
};

/// A detector as the simulation sees it. The sim layer holds no network: whoever links one
/// (graspkit::nets' GraspDetector behind the command line) wraps it in this, converting the
/// frame's RGB to what the network takes.
using FrameDetector = std::function<DetectorOutput(const RenderedFrame& frame)>;

/// How the detector source picks one grasp for an object from the ranked grasps centred on its mask.
enum class GraspPick {
  kBestScore,     ///< The highest-scoring one (SPEC §3, the paper's rule).
  kNearCentroid,  ///< Of those scoring ≥ `keep_fraction` × the best, the one nearest the mask's centroid.
};
/// "score" | "centroid" → pick. @throws std::invalid_argument naming the value.
GraspPick ParseGraspPick(const std::string& name);
std::string ToString(GraspPick pick);

/// The detector source's settings.
struct DetectorSourceParams {
  std::filesystem::path model;  ///< The detector's weights, for messages and reports.
  FrameDetector detect;         ///< @pre not empty.
  bool has_stage2 = false;      ///< Whether `detect` fills DetectorOutput::fused.
  /// Also propose the oracle's grasp, as the first variant ("oracle"), so that a series of trials
  /// compares the detector with it over the same placements.
  bool with_oracle = false;
  GraspPick pick = GraspPick::kNearCentroid;  ///< Measured better than the paper's rule (docs/simulation.md).
  double keep_fraction = 0.5;  ///< For kNearCentroid. @pre in (0, 1].
  /// "refined" (with stage 2): the fused grasp refined on the object's mask (RefineOnMask) with
  /// this tolerance, degrees (the detector's bin width). @pre ≥ 0.
  double refine_tolerance_deg = 10.0;
};

/// The detector source: the rendered frame through the detector, reported as "stage1" and, with
/// stage 2, "fused" and "refined" (after "oracle" when `with_oracle`). For the queried object it picks one of
/// the grasps whose centre lies on that object's mask (`pick`; SPEC §3; the mask is the
/// renderer's segmentation, standing in for the paper's segmentation branch); the depth comes
/// from the rendered depth image (SPEC §2). A variant without a grasp on the object, or whose
/// detection threw, comes back with `failure` set; the oracle's candidate is kept.
/// @throws std::invalid_argument when `params.detect` is empty or `keep_fraction` is outside (0, 1].
std::unique_ptr<GraspSource> MakeDetectorGraspSource(const DetectorSourceParams& params);

/// The highest-scoring grasp whose rounded centre lies on label `object + 1` of `frame`'s
/// segmentation, or nothing.
std::optional<Grasp> BestGraspOnObject(const std::vector<Grasp>& ranked, const RenderedFrame& frame,
                                       int object);

/// The grasp `pick` chooses among those of `ranked` centred on label `object + 1`, or nothing.
/// @pre keep_fraction in (0, 1].
std::optional<Grasp> PickGraspOnObject(const std::vector<Grasp>& ranked, const RenderedFrame& frame, int object,
                                       GraspPick pick, double keep_fraction = 0.5);

}  // namespace graspkit::sim
