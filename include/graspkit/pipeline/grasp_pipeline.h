#pragma once
/// @file
/// The whole chain as one library type: an RGB(-D) image → a grasp per object → the gripper pose
/// in the robot's base frame → the arm's pre-grasp and grasp joints (SPEC §2-§6). What
/// `graspkit demo` and `graspkit detect` run, reachable from C++:
///
///     graspkit::PipelineParams params;                    // the shipped model by default
///     graspkit::GraspPipeline pipeline(params);
///     graspkit::PipelineInput in;
///     in.bgr = rgb; in.depth = depth; in.camera = K; in.X_BC = X_BC;
///     in.robot = graspkit::RobotModel::Ur5().WithTool(X_FT);
///     const graspkit::PipelineResult r = pipeline.Run(in);
///     for (const graspkit::ObjectGrasp& o : r.objects) if (o) use(o.q_grasp);
///
/// Stage 1 (the Faster R-CNN grasp detector, graspkit/nets) gives ranked grasps; stage 2 (SPEC
/// §3-§4), where the model has it, an object mask and rotated object boxes. Objects are the labels
/// of `PipelineInput::object_labels` when given (the simulator's segmentation), else the connected
/// instances of the predicted mask, else the whole image as one object. Each object takes the
/// highest-scoring grasp centred on its mask (angle θ1), whose angle eq 11 replaces by the object
/// box's θ2 when they agree (GraspVariant::kFused; the other variants are the baselines it is
/// measured against). Each object's grasp goes through the camera module (eqs 2-6) and the planner
/// (graspkit/motion/grasp_plan.h). An optional empty-scene image masks the background first.
///
/// Expected failures are per object and carry a status and a reason: no depth input, no valid
/// depth at the grasp centre, out of reach, outside the joint limits, ... Misuse throws.

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "graspkit/core/camera.h"
#include "graspkit/core/grasp.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/core/rotated_box.h"
#include "graspkit/motion/grasp_plan.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/vision/object_masks.h"

namespace graspkit {

/// Which grasp each object gets: the paper's pipeline and the baselines it is measured against
/// (issue 12 item 7). For a model without stage-2 heads and without given labels, kSelected,
/// and kFused give kStage1's grasp.
enum class GraspVariant {
  kStage1,    ///< Stage 1 alone: the top-ranked grasp of the whole image, one object; masks and boxes ignored.
  kSelected,  ///< Per object, the highest-scoring grasp centred on its mask (SPEC §3); its bin angle θ1.
  kFused,     ///< kSelected, then eq 11: θ2 of the object's box replaces θ1 when they agree (the paper's).
  /// kFused, then refined on the object's mask (core/grasp_refinement.h RefineOnMask, past the
  /// paper): θ3, the mask's closing direction from its second moments, replaces the angle when the
  /// two agree within eq 11's T, and the centre moves to the middle of the object's chord along the
  /// opening. Without an object mask, kFused's grasp.
  kRefined,
};

/// "stage1", "selected", "fused", "refined".
const char* ToString(GraspVariant variant);
/// The inverse of ToString. @throws std::invalid_argument naming the value and the choices.
GraspVariant ParseGraspVariant(const std::string& name);

/// Where the objects come from when PipelineInput::object_labels is empty.
enum class ObjectSource {
  kMask,   ///< The instances of the segmentation branch's mask (the paper's).
  /// What stands above the table plane in the depth image (vision::ObjectMasksFromDepth with
  /// PipelineInput::camera): for a depth camera, whose geometry does not depend on what the branch
  /// was trained on. Needs depth and intrinsics; a frame where nothing stands above the table falls
  /// back to kMask.
  kDepth,
};
const char* ToString(ObjectSource s);
/// @throws std::invalid_argument for a name other than "mask" or "depth" (naming it).
ObjectSource ParseObjectSource(const std::string& name);
/// PipelineParams::min_object_area_px's default, px.
inline constexpr int kDefaultMinObjectAreaPx = 100;

/// TablePlaneParams for ObjectSource::kDepth: the defaults with a 5 mm height threshold, the
/// pipeline's smallest object (100 px), and the table found under the central half of the image
/// (ransac_window 0.5).
vision::TablePlaneParams DefaultDepthObjectParams();

/// How the pipeline runs.
struct PipelineParams {
  /// The detector's checkpoint; empty: the default model (nets::ResolveModelPath's search:
  /// $GRASPKIT_MODEL, the installed share/graspkit/models/default.pt, the source tree's).
  std::filesystem::path model;
  nets::DetectorOptions detector;   ///< Device and threads.
  DepthWindowParams depth_window;   ///< The robust depth at the grasp centre (SPEC §2).
  motion::GraspPlanParams plan;     ///< Pre-grasp offset, grasp depth, clearance, flip.
  GraspVariant variant = GraspVariant::kFused;  ///< Which grasp each object gets.
  /// A pixel is an object pixel when the segmentation branch's probability is above this; none:
  /// the model's own (nets::ModelConfig::segmentation_threshold). @pre none or in [0, 1).
  std::optional<double> mask_threshold;
  /// Side of the morphological opening applied to the thresholded mask before its connected
  /// components are taken (vision::LabelComponents), px; 0: none. @pre in [0, 255].
  int mask_opening_px = 3;
  /// Components of the predicted mask smaller than this are dropped, px. @pre ≥ 1.
  int min_object_area_px = kDefaultMinObjectAreaPx;
  ObjectSource objects = ObjectSource::kMask;  ///< Where the objects come from.
  /// With kDepth: how the table and what stands on it are found; `camera` is replaced by
  /// PipelineInput::camera. The height threshold is 5 mm (a flat wrench stands 8 mm proud).
  vision::TablePlaneParams depth_objects = DefaultDepthObjectParams();
  /// Split mask instances that hold several R-CenterNet centres between those boxes
  /// (SplitInstancesByBoxes): touching objects become one object each.
  bool split_by_boxes = true;
  /// R-CenterNet boxes that overlap a higher-scoring one at rotated IoU above this are dropped
  /// before anything uses them (SuppressOverlappingBoxes): an elongated object whose centre
  /// heatmap peaks twice must not be split into two objects. 1: keep every box. @pre in [0, 1].
  double object_box_nms_iou = 0.3;
  /// Background suppression (SPEC §3), with PipelineInput::background: differencing threshold
  /// and opening.
  vision::BackgroundParams background;
  /// Checks every field (plan included). @throws std::invalid_argument naming the bad field and value.
  void Validate() const;
};

/// One image, and what is known about the camera and the arm. Only `bgr` is required: without
/// depth, intrinsics and hand-eye the result stops at the image grasp; without a robot it stops
/// at the base-frame pose.
struct PipelineInput {
  cv::Mat bgr;                               ///< 8-bit BGR colour image. @pre CV_8UC3, not empty.
  cv::Mat depth;                             ///< Optional: CV_32FC1 metres, the size of `bgr`; NaN/0 invalid.
  std::optional<CameraIntrinsics> camera;    ///< With depth: its intrinsics (width × height = image size).
  std::optional<Eigen::Isometry3d> X_BC;     ///< With depth: the camera C in the robot base B.
  std::optional<RobotModel> robot;           ///< The arm; its tool frame T is the gripper centre.
  JointVector q_current = motion::HomeJoints();  ///< Where the arm is now (the IK branch nearest it).
  /// Optional instance labels (CV_8UC1, CV_16UC1 or CV_32SC1, the size of `bgr`): 0 background,
  /// each other value one object. Empty: the instances of the detector's segmentation when it has
  /// the branch, else the whole image is one object.
  cv::Mat object_labels;
  /// Optional image of the empty scene (CV_8UC3, the size of `bgr`): pixels that differ from it
  /// (vision::BackgroundDifferenceMask) are kept, the others painted in the model's fill colour
  /// before detection (background suppression, SPEC §3).
  cv::Mat background;
};

/// What became of one object.
enum class ObjectStatus {
  kOk,                ///< Grasp, pose and joints.
  kNoGrasp,           ///< The detector found no grasp on this object.
  kImageOnly,         ///< No depth, intrinsics or hand-eye given: the image grasp only.
  kNoDepth,           ///< No valid depth around the grasp centre.
  kPoseOnly,          ///< No robot given: grasp and base-frame pose only.
  kNotFromAbove,      ///< The planner's statuses (motion::GraspPlanStatus) ...
  kOutOfReach,
  kOutOfJointLimits,
  kUnreachable,
  kNoDescent,
};
/// "ok", "no_grasp", "image_only", "no_depth", "pose_only", "not_from_above", "out_of_reach",
/// "out_of_joint_limits", "unreachable", "no_descent".
const char* ToString(ObjectStatus status);

/// One object's grasp.
struct ObjectGrasp {
  /// Its value in PipelineInput::object_labels, or its instance (1 = the largest) of the predicted
  /// mask; 0 for the whole image as one object.
  int label = 0;
  ObjectStatus status = ObjectStatus::kNoGrasp;
  std::string reason;              ///< Empty when ok; else one line why.
  /// The grasp planned, in the image's pixels; `score` is the detector's. Its angle is theta_deg.
  std::optional<Grasp> grasp;
  /// The variant's pick before fusion (stage 1's grasp, angle θ1).
  std::optional<Grasp> stage1_grasp;
  double theta1_deg = 0.0;  ///< θ1: stage1_grasp's angle (a bin centre), degrees; 0 without a grasp.
  /// θ2: FineAngleDeg of the object's box (the closing direction it asks for), degrees; none
  /// without a box.
  std::optional<double> theta2_deg;
  double theta_deg = 0.0;   ///< The angle used, degrees in [−90°, 90°): θ2 when fused, else θ1 (θ3 when refined).
  bool fused = false;       ///< Whether eq 11 replaced θ1 by θ2.
  /// GraspVariant::kRefined: θ3, the object mask's closing direction, degrees (none: no mask or a
  /// round one), and whether it replaced the angle.
  std::optional<double> theta3_deg;
  bool refined = false;
  int mask_area_px = 0;     ///< Pixels of the object's mask; 0 for the whole image without a mask.
  /// The object's R-CenterNet box (SPEC §4): the detector's box centred on the object's mask, else
  /// the one overlapping its mask's minimum-area rectangle most. None without the head.
  std::optional<RotatedBox> box;
  std::optional<GripperPose> pose; ///< X_BG, opening_m, depth used (with depth, intrinsics, hand-eye).
  std::optional<motion::GraspPlan> plan;  ///< Pre-grasp/grasp tool poses and joints (with a robot).
  /// Whether the object has a grasp, a pose and joints that reach it.
  explicit operator bool() const { return status == ObjectStatus::kOk; }
};

/// One run.
struct PipelineResult {
  std::vector<ObjectGrasp> objects;  ///< In label order (one entry without labels).
  std::vector<Grasp> ranked;         ///< Every grasp the detector gave, best first.
  /// The instance labels the objects came from: PipelineInput::object_labels, the depth's
  /// (ObjectSource::kDepth) or the predicted mask's (CV_32SC1); empty when the image was one object
  /// (or for GraspVariant::kStage1).
  cv::Mat object_labels;
  /// Where object_labels came from: "given" (PipelineInput::object_labels), "depth"
  /// (ObjectSource::kDepth), "mask" (the branch's instances) or "none" (the image is one object).
  std::string object_source = "none";
  std::vector<RotatedBox> object_boxes;  ///< Every R-CenterNet box the detector gave, best first.
  /// With PipelineInput::background: the foreground mask (CV_8UC1, 255 = kept) and the fraction
  /// of the image it keeps; else empty and none.
  cv::Mat foreground_mask;
  std::optional<double> foreground_fraction;
  nets::DetectionTiming detection;   ///< The detector's time.
  double plan_ms = 0.0;              ///< Selection, depth, pose and IK for every object.
  double total_ms = 0.0;             ///< The whole Run, background suppression included.
};

/// The pipeline: a detector and the settings; reusable across images (not thread-safe: one
/// detector, one Run at a time).
class GraspPipeline {
 public:
  /// Loads the detector from `params.model` (or the default model).
  /// @throws DataError when the model is missing or corrupt; std::invalid_argument for bad params.
  explicit GraspPipeline(const PipelineParams& params);
  /// With a detector of the caller's (any backend, a test double).
  /// @pre detector not null.
  GraspPipeline(std::unique_ptr<nets::GraspDetector> detector, const PipelineParams& params);

  /// Runs the chain on one image.
  /// @throws as CheckPipelineInput.
  PipelineResult Run(const PipelineInput& input);

  /// The model file in use (empty for a detector given by the caller).
  const std::filesystem::path& model() const { return model_; }
  /// The detector's one-line description.
  std::string Describe() const { return detector_->Describe(); }
  const PipelineParams& params() const { return params_; }

 private:
  PipelineParams params_;
  std::filesystem::path model_;
  std::unique_ptr<nets::GraspDetector> detector_;
};

/// The checks GraspPipeline::Run makes of its input before any work (a caller may make them before
/// loading a model).
/// @throws std::invalid_argument when `bgr` is empty or not CV_8UC3, the depth is not CV_32FC1,
///   `object_labels` has another type than CV_8UC1/CV_16UC1/CV_32SC1, `background` is not
///   CV_8UC3, or the current joints are not finite; DataError when the depth, the intrinsics, the
///   labels or the background do not fit the image (the message gives both sizes), or depth is
///   given without intrinsics and hand-eye.
void CheckPipelineInput(const PipelineInput& input);

/// The part after detection for one image grasp: depth → pose → plan, as GraspPipeline::Run does
/// it for each object (`label` is copied into the result; stage1_grasp is `grasp`, θ1 = θ its
/// angle, nothing fused). Needs no detector: a grasp from elsewhere (a label, a reference) takes
/// the same path.
/// @throws as CheckPipelineInput; std::invalid_argument when the grasp's w or h is not finite
///   and > 0 (a grasp of no size has no opening to plan).
ObjectGrasp PlanImageGrasp(const Grasp& grasp, const PipelineInput& input, const PipelineParams& params,
                           int label = 0);

/// The highest-scoring grasp of `ranked` whose rounded centre lies on `label` in `labels`
/// (CV_8UC1, CV_16UC1 or CV_32SC1), or nothing.
std::optional<Grasp> BestGraspOnLabel(const std::vector<Grasp>& ranked, const cv::Mat& labels, int label);

/// The instances of the segmentation branch's mask: the connected components of
/// `object_probability` > params.mask_threshold after an opening of params.mask_opening_px, those
/// of at least params.min_object_area_px (vision::LabelComponents). CV_32SC1, 0 = background,
/// 1..n by decreasing area; all 0 when nothing passes.
/// @throws std::invalid_argument when the probability image is empty or not CV_32FC1.
cv::Mat ObjectLabelsFromProbability(const cv::Mat& object_probability, const PipelineParams& params);

/// Non-maximum suppression of rotated boxes: by decreasing score (ties in order), a box is kept
/// when its rotated IoU with every kept one is at most `max_iou`; non-finite or empty boxes are
/// dropped. Kept boxes come back by decreasing score. @pre max_iou in [0, 1].
/// @throws std::invalid_argument for a bad max_iou.
std::vector<RotatedBox> SuppressOverlappingBoxes(std::vector<RotatedBox> boxes, double max_iou);

/// Splits instances that hold the centres of several R-CenterNet boxes (objects side by side
/// whose masks touch, which the segmentation branch's coarse map joins): each pixel of such an
/// instance goes to the box whose centre is nearest in the box's own axes,
/// ((d·u)/(w/2))² + ((d·v)/(h/2))², u along θ. Boxes whose centre lies off every instance, and
/// instances holding at most one centre, are left as they are. Labels 1..n by decreasing area,
/// CV_32SC1. `labels`: CV_32SC1 (ObjectLabelsFromProbability's output).
/// @throws std::invalid_argument for labels of another type.
cv::Mat SplitInstancesByBoxes(const cv::Mat& labels, const std::vector<RotatedBox>& boxes);

/// The objects GraspPipeline::Run takes from a detection without given labels: the instances of
/// the predicted mask (ObjectLabelsFromProbability), split by the boxes' centres when
/// params.split_by_boxes (SplitInstancesByBoxes). Empty when the model has no segmentation or no
/// instance passes (the whole image is then one object).
cv::Mat ObjectLabelsFromDetection(const nets::DetectionOutput& detection, const PipelineParams& params);

/// The objects of ObjectSource::kDepth: what stands above the table plane in `in.depth`
/// (vision::ObjectMasksFromDepth with params.depth_objects and `in.camera`), split by the boxes'
/// centres when params.split_by_boxes. Empty when nothing stands above the table.
/// @throws DataError without depth or intrinsics, or when the depth holds no table plane (from
///   ObjectMasksFromDepth, which says how much of it the best plane held).
cv::Mat ObjectLabelsFromDepth(const PipelineInput& in, const std::vector<RotatedBox>& object_boxes,
                              const PipelineParams& params);

/// Stage 2 on one detection (SPEC §3-§4, eq 11), before depth and planning: the objects and the
/// grasp params.variant gives each. `object_labels` (CV_8UC1, CV_16UC1 or CV_32SC1, the image's
/// size) holds the objects; empty: the whole image is one object (label 0, the top-ranked grasp,
/// the box that contains its centre, else the best box). kStage1 ignores labels and boxes.
/// An object gets status kNoGrasp when no grasp lies on it,
/// else kImageOnly (not planned yet). In label order.
/// @param tolerance_deg eq 11's T, degrees: the width of stage 1's angle bins (180° / bins).
/// @throws std::invalid_argument for labels of another type or a bad tolerance.
std::vector<ObjectGrasp> SelectObjectGrasps(const nets::DetectionOutput& detection, const cv::Mat& object_labels,
                                            const PipelineParams& params, double tolerance_deg);

/// Eq 11 applied to every ranked grasp with the box SelectObjectGrasps gives the grasp's object:
/// the object is the instance of `object_labels` under the grasp's rounded centre, its box the
/// best box centred on that instance, else the one overlapping the instance's minimum-area
/// rectangle most; a grasp off every instance (or with empty labels) takes the best box that
/// contains its centre. Order, positions and scores are kept (only θ changes), so a pick on the
/// result picks the same grasp as on detection.grasps, and the fused variant of the selection
/// and of the simulation agree. @param tolerance_deg eq 11's T, degrees.
/// @throws std::invalid_argument for labels of another type or a bad tolerance.
std::vector<Grasp> FuseRankedGrasps(const nets::DetectionOutput& detection, const cv::Mat& object_labels,
                                    double tolerance_deg);

/// The grasp an evaluation of one image scores under params.variant (nets::Evaluate's chooser):
/// the objects as GraspPipeline::Run finds them (the predicted mask's instances, or the whole
/// image), and of their grasps the highest-scoring one; nothing when no object has a grasp. A
/// model without stage-2 heads gives the top-ranked grasp for every variant.
/// @param angle_bins stage 1's angle classes (the model's ModelConfig::angle_bins). @pre ≥ 2.
/// @throws std::invalid_argument for bad params or bins.
std::function<std::optional<Grasp>(const nets::DetectionOutput&, const cv::Mat&)> MakeGraspChooser(
    const PipelineParams& params, int angle_bins);
/// As above for the model `model` scores: its angle bins, and its segmentation_threshold when
/// params.mask_threshold is unset (as GraspPipeline::Run takes it), so that eval's objects are
/// detect's.
std::function<std::optional<Grasp>(const nets::DetectionOutput&, const cv::Mat&)> MakeGraspChooser(
    PipelineParams params, const nets::ModelConfig& model);

}  // namespace graspkit
