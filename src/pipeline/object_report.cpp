#include "graspkit/pipeline/object_report.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rotation.h"
#include "graspkit/core/text.h"
#include "graspkit/vision/draw.h"
#include "pipeline/internal.h"

namespace graspkit {
namespace {

nlohmann::json Vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

template <typename T>
nlohmann::json OrNull(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

// A colour per object, well apart on the hue circle, never the box's green nor the grasp's red/blue
// alone (golden-angle hues over orange, yellow, cyan, magenta...).
cv::Vec3b TintOf(int index) {
  const int hue = (15 + index * 50) % 180;  // OpenCV's 8-bit hue is 0..179
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 200, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr.at<cv::Vec3b>(0, 0);
}

}  // namespace

nlohmann::json RotatedBoxToJson(const RotatedBox& b) {
  return {{"x", b.x}, {"y", b.y}, {"w", b.w}, {"h", b.h}, {"theta_deg", RadToDeg(b.theta)}, {"score", b.score}};
}

nlohmann::json ObjectGraspToJson(const ObjectGrasp& o) {
  const bool has = o.grasp.has_value();
  nlohmann::json j = {{"label", o.label},
                      {"status", ToString(o.status)},
                      {"reason", o.reason},
                      {"grasp", has ? GraspToJson(*o.grasp) : nlohmann::json(nullptr)},
                      {"score", has ? nlohmann::json(o.grasp->score) : nlohmann::json(nullptr)},
                      {"stage1_grasp", o.stage1_grasp ? GraspToJson(*o.stage1_grasp) : nlohmann::json(nullptr)},
                      {"theta1_deg", has ? nlohmann::json(o.theta1_deg) : nlohmann::json(nullptr)},
                      {"theta2_deg", OrNull(o.theta2_deg)},
                      {"theta_deg", has ? nlohmann::json(o.theta_deg) : nlohmann::json(nullptr)},
                      {"fused", o.fused},
                      {"theta3_deg", OrNull(o.theta3_deg)},
                      {"refined", o.refined},
                      {"mask_area_px", o.mask_area_px},
                      {"box", o.box ? RotatedBoxToJson(*o.box) : nlohmann::json(nullptr)},
                      {"position_base_m", nullptr},
                      {"rpy_base_deg", nullptr},
                      {"opening_m", nullptr},
                      {"pre_grasp_joints_rad", nullptr},
                      {"joints_rad", nullptr}};
  if (o.pose) {
    const Eigen::Vector3d rpy = RpyFromRotation(o.pose->X_BG.linear());
    j["position_base_m"] = Vec(o.pose->X_BG.translation());
    j["rpy_base_deg"] = {RadToDeg(rpy.x()), RadToDeg(rpy.y()), RadToDeg(rpy.z())};
    j["opening_m"] = o.pose->opening_m;
  }
  if (o.plan && *o.plan) {
    j["pre_grasp_joints_rad"] = Vec(o.plan->q_pre);
    j["joints_rad"] = Vec(o.plan->q_grasp);
  }
  return j;
}

std::string FormatObjectGrasp(const ObjectGrasp& o) {
  std::string out;
  Appendf(&out, "object %d: %s", o.label, ToString(o.status));
  if (!o.reason.empty()) Appendf(&out, " (%s)", o.reason.c_str());
  Appendf(&out, "\n");
  if (o.grasp) {
    const Grasp& g = *o.grasp;
    Appendf(&out, "  grasp x %.1f y %.1f w %.1f h %.1f theta %.1f deg score %.3f", g.x, g.y, g.w, g.h, o.theta_deg,
            g.score);
    if (o.theta2_deg) {
      Appendf(&out, "  (theta1 %.1f, theta2 %.1f: %s)", o.theta1_deg, *o.theta2_deg, o.fused ? "fused" : "not fused");
    }
    if (o.mask_area_px > 0) Appendf(&out, "  mask %d px", o.mask_area_px);
    Appendf(&out, "\n");
  }
  if (o.pose) {
    const Eigen::Vector3d& p = o.pose->X_BG.translation();
    const Eigen::Vector3d rpy = RpyFromRotation(o.pose->X_BG.linear());
    Appendf(&out, "  p_BG (m) %.4f %.4f %.4f  rpy (deg) %.2f %.2f %.2f  opening %.4f m\n", p.x(), p.y(), p.z(),
            RadToDeg(rpy.x()), RadToDeg(rpy.y()), RadToDeg(rpy.z()), o.pose->opening_m);
  }
  if (o.plan && *o.plan) {
    Appendf(&out, "  joints (deg)");
    for (int i = 0; i < 6; ++i) Appendf(&out, " %.2f", RadToDeg(o.plan->q_grasp[i]));
    Appendf(&out, "\n");
  }
  return out;
}

void DrawPipelineResult(cv::Mat& image, const PipelineResult& r, const ResultDrawStyle& style) {
  GRASPKIT_CHECK_ARG(!image.empty() && image.type() == CV_8UC3, "the image to draw on must be CV_8UC3, got type ",
                     image.type());
  GRASPKIT_CHECK_ARG(std::isfinite(style.mask_alpha) && style.mask_alpha >= 0 && style.mask_alpha <= 1,
                     "mask_alpha must be in [0, 1], got ", style.mask_alpha);
  GRASPKIT_CHECK_ARG(style.thickness_px >= 1, "thickness_px must be >= 1, got ", style.thickness_px);
  const cv::Mat& labels = r.object_labels;
  if (!labels.empty()) {
    GRASPKIT_CHECK_ARG(labels.size() == image.size(), "the result's labels are ", labels.cols, "x", labels.rows,
                       ", the image ", image.cols, "x", image.rows);
    std::map<int, cv::Vec3b> tint;
    for (size_t k = 0; k < r.objects.size(); ++k) tint[r.objects[k].label] = TintOf(static_cast<int>(k));
    const double a = style.mask_alpha;
    for (int row = 0; row < image.rows; ++row) {
      for (int col = 0; col < image.cols; ++col) {
        const int l = internal::LabelAt(labels, row, col);
        if (l == 0) continue;
        const auto it = tint.find(l);
        const cv::Vec3b t = it != tint.end() ? it->second : TintOf(static_cast<int>(tint.size()));
        cv::Vec3b& p = image.at<cv::Vec3b>(row, col);
        for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<std::uint8_t>((1 - a) * p[c] + a * t[c]);
      }
    }
  }
  std::vector<Grasp> grasps;
  for (const ObjectGrasp& o : r.objects) {
    if (o.box && o.box->IsFinite()) {
      const Corners c = o.box->ToCorners();
      std::vector<cv::Point> poly;
      for (const Eigen::Vector2d& p : c) poly.emplace_back(cvRound(p.x()), cvRound(p.y()));
      cv::polylines(image, poly, true, style.box_bgr, style.thickness_px, cv::LINE_AA);
    }
    if (o.grasp) grasps.push_back(*o.grasp);
  }
  DrawStyle grasp_style;
  grasp_style.thickness_px = style.thickness_px;
  DrawGrasps(image, grasps, grasp_style);
}

nlohmann::json PipelineResultToJson(const PipelineResult& r, int top) {
  nlohmann::json grasps = nlohmann::json::array(), objects = nlohmann::json::array();
  for (int i = 0; i < top && i < static_cast<int>(r.ranked.size()); ++i) grasps.push_back(GraspToJson(r.ranked[i]));
  for (const ObjectGrasp& o : r.objects) objects.push_back(ObjectGraspToJson(o));
  return {{"grasps", grasps},
          {"objects", objects},
          {"object_source", r.object_source},
          {"foreground_fraction", r.foreground_fraction ? nlohmann::json(*r.foreground_fraction) : nlohmann::json()},
          {"model_ms", r.detection.model_ms},
          {"plan_ms", r.plan_ms},
          {"ms", {{"detect", r.detection.total_ms}, {"plan", r.plan_ms}, {"total", r.total_ms}}}};
}

std::string FormatPipelineResult(const PipelineResult& r, int top) {
  const int n = std::min<int>(top, static_cast<int>(r.ranked.size()));
  std::string s;
  Appendf(&s, "%d grasp(s) in %.1f ms (model %.1f ms)\n", n, r.detection.total_ms, r.detection.model_ms);
  if (r.foreground_fraction) Appendf(&s, "background masked: %.1f%% of the image kept\n", 100 * *r.foreground_fraction);
  Appendf(&s, "%-4s %8s %8s %8s %8s %9s %7s\n", "rank", "x", "y", "w", "h", "theta_deg", "score");
  for (int i = 0; i < n; ++i) {
    const Grasp& g = r.ranked[i];
    Appendf(&s, "%-4d %8.1f %8.1f %8.1f %8.1f %9.1f %7.3f\n", i + 1, g.x, g.y, g.w, g.h, RadToDeg(g.theta), g.score);
  }
  Appendf(&s, "%zu object(s) (from %s)\n", r.objects.size(), r.object_source.c_str());
  for (const ObjectGrasp& o : r.objects) s += FormatObjectGrasp(o);
  return s;
}

void DrawRankedGrasps(cv::Mat& image, const PipelineResult& result, int top) {
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(std::max(top, 0)), result.ranked.size());
  DrawStyle thin;
  thin.thickness_px = 1;
  DrawGrasps(image, std::vector<Grasp>(result.ranked.rend() - static_cast<std::ptrdiff_t>(n), result.ranked.rend()), thin);
}

}  // namespace graspkit
