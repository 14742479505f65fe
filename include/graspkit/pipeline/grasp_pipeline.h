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
/// Stage 1 (the Faster R-CNN grasp detector, graspkit/nets) gives ranked grasps. Objects are the
/// labels of `PipelineInput::object_labels` when given (a segmentation: the simulator's, or the
/// stage-2 branch once it exists), each taking the highest-scoring grasp centred on it (SPEC §3);
/// without labels the image is one object with the best grasp. Each object's grasp goes through
/// the camera module (eqs 2-6) and the planner (graspkit/motion/grasp_plan.h).
///
/// Expected failures are per object and carry a status and a reason: no depth input, no valid
/// depth at the grasp centre, out of reach, outside the joint limits, ... Misuse throws.

#include <filesystem>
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
#include "graspkit/motion/grasp_plan.h"
#include "graspkit/nets/grasp_detector.h"

namespace graspkit {

/// How the pipeline runs.
struct PipelineParams {
  /// The detector's checkpoint; empty: the default model (nets::ResolveModelPath's search:
  /// $GRASPKIT_MODEL, the installed share/graspkit/models/default.pt, the source tree's).
  std::filesystem::path model;
  nets::DetectorOptions detector;   ///< Device and threads.
  DepthWindowParams depth_window;   ///< The robust depth at the grasp centre (SPEC §2).
  motion::GraspPlanParams plan;     ///< Pre-grasp offset, grasp depth, clearance, flip.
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
  /// each other value one object. Empty: the whole image is one object.
  cv::Mat object_labels;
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
  int label = 0;  ///< Its value in PipelineInput::object_labels (0 without labels).
  ObjectStatus status = ObjectStatus::kNoGrasp;
  std::string reason;              ///< Empty when ok; else one line why.
  std::optional<Grasp> grasp;      ///< In the image's pixels; `score` is the detector's.
  std::optional<GripperPose> pose; ///< X_BG, opening_m, depth used (with depth, intrinsics, hand-eye).
  std::optional<motion::GraspPlan> plan;  ///< Pre-grasp/grasp tool poses and joints (with a robot).
  /// Whether the object has a grasp, a pose and joints that reach it.
  explicit operator bool() const { return status == ObjectStatus::kOk; }
};

/// One run.
struct PipelineResult {
  std::vector<ObjectGrasp> objects;  ///< In label order (one entry without labels).
  std::vector<Grasp> ranked;         ///< Every grasp the detector gave, best first.
  nets::DetectionTiming detection;   ///< The detector's time.
  double plan_ms = 0.0;              ///< Depth, pose and IK for every object.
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
  /// @throws std::invalid_argument when `bgr` is empty or not CV_8UC3, or `object_labels` has
  ///   another type; DataError when the depth, the intrinsics or the labels do not fit the image
  ///   (the message gives both sizes), or depth is given without intrinsics and hand-eye.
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

/// The part after detection for one image grasp: depth → pose → plan, as GraspPipeline::Run does
/// it for each object (`label` is copied into the result). Needs no detector: a grasp from
/// elsewhere (a label, a reference) takes the same path.
/// @throws as GraspPipeline::Run for an input that does not fit together.
ObjectGrasp PlanImageGrasp(const Grasp& grasp, const PipelineInput& input, const PipelineParams& params,
                           int label = 0);

/// The highest-scoring grasp of `ranked` whose rounded centre lies on `label` in `labels`
/// (CV_8UC1, CV_16UC1 or CV_32SC1), or nothing.
std::optional<Grasp> BestGraspOnLabel(const std::vector<Grasp>& ranked, const cv::Mat& labels, int label);

}  // namespace graspkit
