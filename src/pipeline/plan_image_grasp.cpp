#include "graspkit/pipeline/grasp_pipeline.h"
#include "pipeline/internal.h"

#include <cmath>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/vision/image_view.h"

namespace graspkit {
namespace {

std::string SizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

bool IsLabelType(int type) { return type == CV_8UC1 || type == CV_16UC1 || type == CV_32SC1; }

ObjectStatus FromPlan(motion::GraspPlanStatus s) {
  switch (s) {
    case motion::GraspPlanStatus::kOk:
      return ObjectStatus::kOk;
    case motion::GraspPlanStatus::kNotFromAbove:
      return ObjectStatus::kNotFromAbove;
    case motion::GraspPlanStatus::kOutOfReach:
      return ObjectStatus::kOutOfReach;
    case motion::GraspPlanStatus::kOutOfJointLimits:
      return ObjectStatus::kOutOfJointLimits;
    case motion::GraspPlanStatus::kUnreachable:
      return ObjectStatus::kUnreachable;
    case motion::GraspPlanStatus::kNoDescent:
      return ObjectStatus::kNoDescent;
  }
  return ObjectStatus::kUnreachable;
}

}  // namespace

namespace internal {

int LabelAt(const cv::Mat& labels, int row, int col) {
  switch (labels.type()) {
    case CV_8UC1:
      return labels.at<std::uint8_t>(row, col);
    case CV_16UC1:
      return labels.at<std::uint16_t>(row, col);
    default:
      return labels.at<std::int32_t>(row, col);
  }
}

}  // namespace internal

void CheckPipelineInput(const PipelineInput& in) {
  GRASPKIT_CHECK_ARG(!in.bgr.empty(), "the colour image is empty");
  GRASPKIT_CHECK_ARG(in.bgr.type() == CV_8UC3, "the colour image must be 8-bit BGR (CV_8UC3), got type ",
                     in.bgr.type());
  const std::string image = SizeText(in.bgr.cols, in.bgr.rows);
  if (!in.depth.empty()) {
    GRASPKIT_CHECK_ARG(in.depth.type() == CV_32FC1, "the depth image must be CV_32FC1 metres, got type ",
                       in.depth.type());
    GRASPKIT_CHECK_DATA(in.depth.size() == in.bgr.size(), "the depth image is ", SizeText(in.depth.cols, in.depth.rows),
                        ", the colour image ", image);
    GRASPKIT_CHECK_DATA(in.camera.has_value() && in.X_BC.has_value(),
                        "depth needs the camera intrinsics and the hand-eye transform X_BC too");
  }
  if (in.camera) {
    GRASPKIT_CHECK_DATA(in.camera->width == in.bgr.cols && in.camera->height == in.bgr.rows,
                        "the camera intrinsics are for ", SizeText(in.camera->width, in.camera->height),
                        " images, the colour image is ", image);
  }
  if (!in.object_labels.empty()) {
    GRASPKIT_CHECK_ARG(IsLabelType(in.object_labels.type()),
                       "object labels must be CV_8UC1, CV_16UC1 or CV_32SC1, got type ", in.object_labels.type());
    GRASPKIT_CHECK_DATA(in.object_labels.size() == in.bgr.size(), "the object labels are ",
                        SizeText(in.object_labels.cols, in.object_labels.rows), ", the colour image ", image);
  }
  if (!in.background.empty()) {
    GRASPKIT_CHECK_ARG(in.background.type() == CV_8UC3, "the background image must be 8-bit BGR (CV_8UC3), got type ",
                       in.background.type());
    GRASPKIT_CHECK_DATA(in.background.size() == in.bgr.size(), "the background image is ",
                        SizeText(in.background.cols, in.background.rows), ", the colour image ", image);
  }
  GRASPKIT_CHECK_ARG(in.q_current.allFinite(), "the current joints are not finite");
}

using internal::LabelAt;

const char* ToString(ObjectStatus status) {
  switch (status) {
    case ObjectStatus::kOk:
      return "ok";
    case ObjectStatus::kNoGrasp:
      return "no_grasp";
    case ObjectStatus::kImageOnly:
      return "image_only";
    case ObjectStatus::kNoDepth:
      return "no_depth";
    case ObjectStatus::kPoseOnly:
      return "pose_only";
    case ObjectStatus::kNotFromAbove:
      return "not_from_above";
    case ObjectStatus::kOutOfReach:
      return "out_of_reach";
    case ObjectStatus::kOutOfJointLimits:
      return "out_of_joint_limits";
    case ObjectStatus::kUnreachable:
      return "unreachable";
    case ObjectStatus::kNoDescent:
      return "no_descent";
  }
  return "unknown";
}

std::optional<Grasp> BestGraspOnLabel(const std::vector<Grasp>& ranked, const cv::Mat& labels, int label) {
  GRASPKIT_CHECK_ARG(IsLabelType(labels.type()), "object labels must be CV_8UC1, CV_16UC1 or CV_32SC1");
  std::optional<Grasp> best;
  for (const Grasp& g : ranked) {
    if (!std::isfinite(g.x) || !std::isfinite(g.y)) continue;
    const int col = static_cast<int>(std::lround(g.x)), row = static_cast<int>(std::lround(g.y));
    if (col < 0 || row < 0 || col >= labels.cols || row >= labels.rows) continue;
    if (LabelAt(labels, row, col) != label) continue;
    if (!best || g.score > best->score) best = g;
  }
  return best;
}

ObjectGrasp PlanImageGrasp(const Grasp& grasp, const PipelineInput& in, const PipelineParams& params, int label) {
  CheckPipelineInput(in);
  // Checked here, not only in GraspToBase, so that a grasp of no size is refused with or without depth.
  GRASPKIT_CHECK_ARG(std::isfinite(grasp.w) && std::isfinite(grasp.h) && grasp.w > 0 && grasp.h > 0,
                     "grasp width and height must be finite and > 0, got w=", grasp.w, " h=", grasp.h);
  ObjectGrasp out;
  out.label = label;
  out.grasp = grasp;
  out.stage1_grasp = grasp;
  out.theta1_deg = out.theta_deg = RadToDeg(grasp.theta);
  if (in.depth.empty() || !in.camera || !in.X_BC) {
    out.status = ObjectStatus::kImageOnly;
    out.reason = "no depth image, camera intrinsics and hand-eye transform: the image grasp only";
    return out;
  }
  const bool inside = std::isfinite(grasp.x) && std::isfinite(grasp.y) && grasp.x >= 0 && grasp.y >= 0 &&
                      grasp.x <= in.depth.cols - 1 && grasp.y <= in.depth.rows - 1;
  if (!inside) {
    out.status = ObjectStatus::kNoDepth;
    out.reason = internal::Concat("the grasp centre (", grasp.x, ", ", grasp.y, ") lies outside the ",
                                  SizeText(in.depth.cols, in.depth.rows), " depth image");
    return out;
  }
  try {
    out.pose = GraspToBase(grasp, ViewOfDepth(in.depth), *in.camera, *in.X_BC, params.depth_window);
  } catch (const DataError& e) {  // the sizes are checked above: no valid depth, or a lens that does not invert there
    out.status = ObjectStatus::kNoDepth;
    out.reason = e.what();
    return out;
  }
  if (!in.robot) {
    out.status = ObjectStatus::kPoseOnly;
    out.reason = "no robot model: the base-frame pose only";
    return out;
  }
  out.plan = motion::PlanGrasp(*in.robot, *out.pose, in.q_current, params.plan);
  out.status = FromPlan(out.plan->status);
  out.reason = out.plan->reason;
  return out;
}

}  // namespace graspkit
