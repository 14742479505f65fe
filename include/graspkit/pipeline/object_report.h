#pragma once
/// @file
/// One object's result as `graspkit detect` prints it, and the picture it draws. As JSON
/// (`--json`, for programs that pass results on):
///
///     {"label", "status", "reason",
///      "grasp": {"x","y","w","h","theta_deg","score"} | null,     the grasp planned (fused angle)
///      "score" | null,
///      "stage1_grasp": {...} | null,                               the pick before fusion (θ1)
///      "theta1_deg" | null, "theta2_deg" | null, "theta_deg" | null, "fused": bool,
///      "mask_area_px",
///      "box": {"x","y","w","h","theta_deg","score"} | null,        the R-CenterNet box
///      "position_base_m": [3] | null, "rpy_base_deg": [3] | null, "opening_m" | null,
///      "pre_grasp_joints_rad": [6] | null, "joints_rad": [6] | null}
///
/// Pixels for the image part, degrees for angles (θ in Grasp's convention; rpy about the base
/// frame B's axes), metres in B, joints in radians; null where the pipeline stopped before that
/// part (the status says why) or the model has no such output (θ2 and the box without the
/// R-CenterNet head).

#include <string>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>

#include "graspkit/core/rotated_box.h"
#include "graspkit/pipeline/grasp_pipeline.h"

namespace graspkit {

/// The object's result as JSON (the schema above).
nlohmann::json ObjectGraspToJson(const ObjectGrasp& object);

/// A rotated box as {"x", "y", "w", "h", "theta_deg", "score"} (pixels, degrees).
nlohmann::json RotatedBoxToJson(const RotatedBox& box);

/// As text: "object L: status (reason)", the grasp with θ1, θ2 and whether they were fused, then
/// the base-frame pose and the joints (degrees) when the pipeline got that far.
std::string FormatObjectGrasp(const ObjectGrasp& object);

/// A whole run as `graspkit detect --json` reports it: "grasps" (the first `top` of the ranked
/// list), "objects" (ObjectGraspToJson each), "object_source", "foreground_fraction" (null without
/// a background image), "model_ms", "plan_ms" and "ms" {"detect", "plan", "total"}.
nlohmann::json PipelineResultToJson(const PipelineResult& result, int top);

/// A whole run as text: the time, the background kept, the first `top` ranked grasps as a table,
/// then each object (FormatObjectGrasp).
std::string FormatPipelineResult(const PipelineResult& result, int top);

/// How DrawPipelineResult draws.
struct ResultDrawStyle {
  double mask_alpha = 0.4;          ///< How much of an object's tint is mixed into its pixels. @pre in [0, 1].
  cv::Scalar box_bgr{0, 200, 0};    ///< The object box: green.
  int thickness_px = 2;             ///< Lines of boxes and grasps. @pre ≥ 1.
};

/// Draws one run on `image` (the colour image it ran on: 8-bit, 3 channels, its size) in place, as
/// the paper's Figs 6-7: each object's mask tinted in a colour of its own, its rotated object box
/// (green), and its chosen grasp as vision/draw.h draws grasps (red jaw plates, blue opening).
/// @throws std::invalid_argument when the image is empty or not CV_8UC3, the result's labels are
///   of another size, or the style is out of range.
void DrawPipelineResult(cv::Mat& image, const PipelineResult& result, const ResultDrawStyle& style = {});

/// Draws the first `top` ranked grasps of `result` thin (1 px), the best last so that it lies on
/// top, as `detect --top N -o` does under DrawPipelineResult. @throws as DrawGrasps.
void DrawRankedGrasps(cv::Mat& image, const PipelineResult& result, int top);

}  // namespace graspkit
