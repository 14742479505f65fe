// Stage 2 after the network (SPEC §3-§4): objects from labels or the predicted mask, the grasp on
// each object's mask, its R-CenterNet box and eq 11's fusion; the variants measured against it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/grasp_refinement.h"
#include "graspkit/core/rotated_iou.h"
#include "graspkit/pipeline/grasp_pipeline.h"
#include "pipeline/internal.h"

namespace graspkit {
namespace {

using internal::LabelAt;

// The instances of a label image in one form: `index` (CV_32SC1) holds 1..n for the label values
// values[0..n-1] (ascending), 0 for background; `areas[i]` counts label values[i].
struct Instances {
  cv::Mat index;
  std::vector<int> values;
  std::vector<int> areas;
  std::vector<RotatedBox> min_area_boxes;  // ObjectBoxes of `index`
  std::vector<PixelMoments> moments;       // each instance's pixels (GraspVariant::kRefined)
};

Instances IndexInstances(const cv::Mat& labels) {
  std::map<int, int> area_of;
  for (int row = 0; row < labels.rows; ++row) {
    for (int col = 0; col < labels.cols; ++col) {
      const int l = LabelAt(labels, row, col);
      if (l != 0) ++area_of[l];
    }
  }
  Instances out;
  std::map<int, int> index_of;
  for (const auto& [value, area] : area_of) {
    out.values.push_back(value);
    out.areas.push_back(area);
    index_of[value] = static_cast<int>(out.values.size());
  }
  out.index = cv::Mat(labels.size(), CV_32SC1, cv::Scalar(0));
  out.moments.resize(out.values.size());
  for (int row = 0; row < labels.rows; ++row) {
    for (int col = 0; col < labels.cols; ++col) {
      const int l = LabelAt(labels, row, col);
      if (l == 0) continue;
      const int i = index_of[l];
      out.index.at<std::int32_t>(row, col) = i;
      out.moments[i - 1].Add(col, row);
    }
  }
  vision::ObjectMasks masks;
  masks.labels = out.index;
  masks.count = static_cast<int>(out.values.size());
  masks.areas_px = out.areas;
  out.min_area_boxes = vision::ObjectBoxes(masks);
  return out;
}

Grasp AsGrasp(const RotatedBox& b) { return Grasp{b.x, b.y, b.w, b.h, b.theta, b.score}; }

// Whether the rounded pixel (u, v) lies on instance `index` of `labels` (CV_32SC1).
bool OnInstance(const cv::Mat& labels, double u, double v, int index) {
  if (!std::isfinite(u) || !std::isfinite(v)) return false;
  const long col = std::lround(u), row = std::lround(v);
  if (col < 0 || row < 0 || col >= labels.cols || row >= labels.rows) return false;
  return labels.at<std::int32_t>(static_cast<int>(row), static_cast<int>(col)) == index;
}

// The object's R-CenterNet box: the best box centred on the instance, else the one that overlaps
// the instance's minimum-area rectangle most (IoU > 0) and is centred on no other instance (that
// one is the other object's box), else none.
std::optional<RotatedBox> BoxOnInstance(const std::vector<RotatedBox>& boxes, const cv::Mat& index, int i,
                                        const RotatedBox& instance_box) {
  for (const RotatedBox& b : boxes) {
    if (b.IsFinite() && OnInstance(index, b.x, b.y, i)) return b;
  }
  std::optional<RotatedBox> best;
  double best_iou = 0.0;
  for (const RotatedBox& b : boxes) {
    const long col = b.IsFinite() ? std::lround(b.x) : -1, row = b.IsFinite() ? std::lround(b.y) : -1;
    if (col >= 0 && row >= 0 && col < index.cols && row < index.rows &&
        index.at<std::int32_t>(static_cast<int>(row), static_cast<int>(col)) != 0)
      continue;  // centred on another object: that one's box
    const double iou = b.IsFinite() ? RotatedIoU(AsGrasp(b), AsGrasp(instance_box)) : 0.0;
    if (iou > best_iou) {
      best_iou = iou;
      best = b;
    }
  }
  return best;
}

// The whole image as one object: the best box that contains the grasp centre, else the best box.
std::optional<RotatedBox> BoxForImage(const std::vector<RotatedBox>& boxes, const std::optional<Grasp>& g) {
  for (const RotatedBox& b : boxes) {
    if (g && b.IsFinite() && b.Contains(g->x, g->y)) return b;
  }
  for (const RotatedBox& b : boxes) {
    if (b.IsFinite()) return b;
  }
  return std::nullopt;
}

// Fills the grasp part of `o` from the variant's pick `g` (θ1) and the object's box.
void Decide(const std::optional<Grasp>& g, GraspVariant variant, double tolerance_deg, ObjectGrasp& o) {
  if (o.box) o.theta2_deg = FineAngleDeg(*o.box);
  if (!g) {
    o.status = ObjectStatus::kNoGrasp;
    return;
  }
  o.stage1_grasp = *g;
  o.theta1_deg = RadToDeg(g->theta);
  o.theta_deg = o.theta1_deg;
  o.grasp = *g;
  if (variant == GraspVariant::kFused || variant == GraspVariant::kRefined) {
    const AngleFusion f = FuseAngles(o.theta1_deg, g->x, g->y, o.box, tolerance_deg);
    o.fused = f.fused;
    o.theta_deg = f.theta_deg;
    if (f.fused) o.grasp = WithAngleDeg(*g, f.theta_deg);
  }
  o.status = ObjectStatus::kImageOnly;
  o.reason = "selected in the image, not planned";
}

// GraspVariant::kRefined on instance i (1-based) of `inst`: RefineOnMask, the one rule.
void Refine(const Instances& inst, int i, double tolerance_deg, ObjectGrasp& o) {
  const auto on_object = [&inst, i](double u, double v) { return OnInstance(inst.index, u, v, i); };
  const MaskRefinement r = RefineOnMask(*o.grasp, inst.moments[i - 1], on_object, tolerance_deg);
  o.theta3_deg = r.theta3_deg;
  o.refined = r.angle_replaced;
  o.grasp = r.grasp;
  o.theta_deg = RadToDeg(r.grasp.theta);
}

}  // namespace

const char* ToString(GraspVariant variant) {
  switch (variant) {
    case GraspVariant::kStage1:
      return "stage1";
    case GraspVariant::kSelected:
      return "selected";
    case GraspVariant::kFused:
      return "fused";
    case GraspVariant::kRefined:
      return "refined";
  }
  return "unknown";
}

GraspVariant ParseGraspVariant(const std::string& name) {
  for (const GraspVariant v : {GraspVariant::kStage1, GraspVariant::kSelected, GraspVariant::kFused,
                               GraspVariant::kRefined}) {
    if (name == ToString(v)) return v;
  }
  throw std::invalid_argument("unknown grasp variant \"" + name + "\" (stage1, selected, fused or refined)");
}

const char* ToString(ObjectSource s) { return s == ObjectSource::kDepth ? "depth" : "mask"; }

ObjectSource ParseObjectSource(const std::string& name) {
  if (name == "mask") return ObjectSource::kMask;
  if (name == "depth") return ObjectSource::kDepth;
  throw std::invalid_argument("unknown object source \"" + name + "\" (mask or depth)");
}

vision::TablePlaneParams DefaultDepthObjectParams() {
  vision::TablePlaneParams p;
  p.height_threshold_m = 0.005;
  p.ransac_window = 0.5;  // the table under the image's centre (a platform above a floor)
  p.min_area_px = kDefaultMinObjectAreaPx;
  return p;
}

void PipelineParams::Validate() const {
  GRASPKIT_CHECK_ARG(!mask_threshold || (std::isfinite(*mask_threshold) && *mask_threshold >= 0.0 && *mask_threshold < 1.0),
                     "mask_threshold must be in [0, 1), got ", mask_threshold.value_or(0.0));
  GRASPKIT_CHECK_ARG(mask_opening_px >= 0 && mask_opening_px <= 255,
                     "mask_opening_px must be in [0, 255], got ", mask_opening_px);
  GRASPKIT_CHECK_ARG(min_object_area_px >= 1, "min_object_area_px must be >= 1, got ", min_object_area_px);
  GRASPKIT_CHECK_ARG(object_box_nms_iou >= 0.0 && object_box_nms_iou <= 1.0,
                     "object_box_nms_iou must be in [0, 1], got ", object_box_nms_iou);
  GRASPKIT_CHECK_ARG(std::isfinite(background.threshold) && background.threshold >= 0.0,
                     "background.threshold must be finite and >= 0, got ", background.threshold);
  GRASPKIT_CHECK_ARG(background.opening_px >= 0, "background.opening_px must be >= 0, got ",
                     background.opening_px);
  if (objects == ObjectSource::kDepth) {
    GRASPKIT_CHECK_ARG(std::isfinite(depth_objects.height_threshold_m) && depth_objects.height_threshold_m > 0.0,
                       "depth_objects.height_threshold_m must be finite and > 0, got ", depth_objects.height_threshold_m);
    GRASPKIT_CHECK_ARG(depth_objects.ransac_window > 0.0 && depth_objects.ransac_window <= 1.0,
                       "depth_objects.ransac_window must be in (0, 1], got ", depth_objects.ransac_window);
    GRASPKIT_CHECK_ARG(depth_objects.min_area_px >= 0, "depth_objects.min_area_px must be >= 0, got ",
                       depth_objects.min_area_px);
  }
  plan.Validate();
}

cv::Mat ObjectLabelsFromProbability(const cv::Mat& probability, const PipelineParams& params) {
  GRASPKIT_CHECK_ARG(!probability.empty() && probability.type() == CV_32FC1,
                     "the object probability must be a non-empty CV_32FC1 image, got type ",
                     probability.type(), " of ", probability.cols, "x", probability.rows);
  params.Validate();
  const double threshold = params.mask_threshold.value_or(nets::ModelConfig{}.segmentation_threshold);
  const cv::Mat binary = probability > threshold;  // CV_8UC1, 255 where above (NaN is not)
  return vision::LabelComponents(binary, params.mask_opening_px, params.min_object_area_px).labels;
}

std::vector<RotatedBox> SuppressOverlappingBoxes(std::vector<RotatedBox> boxes, double max_iou) {
  GRASPKIT_CHECK_ARG(max_iou >= 0.0 && max_iou <= 1.0, "box NMS IoU must be in [0, 1], got ", max_iou);
  boxes.erase(std::remove_if(boxes.begin(), boxes.end(),
                             [](const RotatedBox& b) { return !b.IsFinite() || !(b.w > 0.0) || !(b.h > 0.0); }),
              boxes.end());
  std::stable_sort(boxes.begin(), boxes.end(), [](const RotatedBox& a, const RotatedBox& b) { return a.score > b.score; });
  if (max_iou >= 1.0) return boxes;
  const auto as_rect = [](const RotatedBox& b) { return Grasp{b.x, b.y, b.w, b.h, b.theta, b.score}; };
  std::vector<RotatedBox> kept;
  for (const RotatedBox& b : boxes) {
    const bool overlaps = std::any_of(kept.begin(), kept.end(), [&](const RotatedBox& k) {
      return RotatedIoU(as_rect(b), as_rect(k)) > max_iou;
    });
    if (!overlaps) kept.push_back(b);
  }
  return kept;
}

cv::Mat SplitInstancesByBoxes(const cv::Mat& labels, const std::vector<RotatedBox>& boxes) {
  GRASPKIT_CHECK_ARG(labels.type() == CV_32SC1, "instance labels must be CV_32SC1, got type ", labels.type());
  double max_label = 0.0;
  if (!labels.empty()) cv::minMaxLoc(labels, nullptr, &max_label);
  const int n = static_cast<int>(max_label);
  // The boxes whose centre lies on each instance.
  std::vector<std::vector<RotatedBox>> centred(n + 1);
  for (const RotatedBox& b : boxes) {
    if (!b.IsFinite() || b.w <= 0.0 || b.h <= 0.0) continue;
    const long col = std::lround(b.x), row = std::lround(b.y);
    if (col < 0 || row < 0 || col >= labels.cols || row >= labels.rows) continue;
    const int l = labels.at<std::int32_t>(static_cast<int>(row), static_cast<int>(col));
    if (l > 0) centred[l].push_back(b);
  }
  // New ids: an instance keeps one, or takes one per box it holds.
  std::vector<int> first_id(n + 1, 0);
  int next = 1;
  for (int l = 1; l <= n; ++l) {
    first_id[l] = next;
    next += std::max<int>(1, static_cast<int>(centred[l].size()));
  }
  cv::Mat split(labels.size(), CV_32SC1, cv::Scalar(0));
  std::vector<int> area(next, 0);
  for (int row = 0; row < labels.rows; ++row) {
    for (int col = 0; col < labels.cols; ++col) {
      const int l = labels.at<std::int32_t>(row, col);
      if (l <= 0) continue;
      int id = first_id[l];
      if (centred[l].size() > 1) {
        double best = std::numeric_limits<double>::infinity();
        for (size_t k = 0; k < centred[l].size(); ++k) {
          const RotatedBox& b = centred[l][k];
          const double dx = col - b.x, dy = row - b.y;
          const double along = (dx * std::cos(b.theta) + dy * std::sin(b.theta)) / (0.5 * b.w);
          const double across = (-dx * std::sin(b.theta) + dy * std::cos(b.theta)) / (0.5 * b.h);
          const double d = along * along + across * across;
          if (d < best) {
            best = d;
            id = first_id[l] + static_cast<int>(k);
          }
        }
      }
      split.at<std::int32_t>(row, col) = id;
      ++area[id];
    }
  }
  // 1..m by decreasing area, as LabelComponents numbers them; empty ids vanish.
  std::vector<int> ids;
  for (int id = 1; id < next; ++id) {
    if (area[id] > 0) ids.push_back(id);
  }
  std::stable_sort(ids.begin(), ids.end(), [&](int a, int b) { return area[a] > area[b]; });
  std::vector<int> renumber(next, 0);
  for (size_t k = 0; k < ids.size(); ++k) renumber[ids[k]] = static_cast<int>(k) + 1;
  for (int row = 0; row < split.rows; ++row) {
    auto* p = split.ptr<std::int32_t>(row);
    for (int col = 0; col < split.cols; ++col) p[col] = renumber[p[col]];
  }
  return split;
}

cv::Mat ObjectLabelsFromDetection(const nets::DetectionOutput& detection, const PipelineParams& params) {
  if (detection.object_probability.empty()) return cv::Mat();
  cv::Mat labels = ObjectLabelsFromProbability(detection.object_probability, params);
  if (cv::countNonZero(labels) == 0) return cv::Mat();  // no instance: the whole image is one object
  if (params.split_by_boxes && !detection.object_boxes.empty()) {
    labels = SplitInstancesByBoxes(labels, detection.object_boxes);
  }
  return labels;
}

cv::Mat ObjectLabelsFromDepth(const PipelineInput& in, const std::vector<RotatedBox>& object_boxes,
                              const PipelineParams& params) {
  GRASPKIT_CHECK_DATA(!in.depth.empty() && in.camera,
                      "objects from depth need a depth image and its camera's intrinsics, and the input has ",
                      in.depth.empty() ? "no depth image" : "no intrinsics");
  vision::TablePlaneParams tp = params.depth_objects;
  tp.camera = *in.camera;
  cv::Mat labels = vision::ObjectMasksFromDepth(in.depth, tp).labels;
  if (cv::countNonZero(labels) == 0) return cv::Mat();
  if (params.split_by_boxes && !object_boxes.empty()) labels = SplitInstancesByBoxes(labels, object_boxes);
  return labels;
}

std::vector<ObjectGrasp> SelectObjectGrasps(const nets::DetectionOutput& detection, const cv::Mat& labels,
                                            const PipelineParams& params, double tolerance_deg) {
  GRASPKIT_CHECK_ARG(std::isfinite(tolerance_deg) && tolerance_deg >= 0.0,
                     "the fusion tolerance T must be finite and >= 0 degrees, got ", tolerance_deg);
  const std::vector<Grasp>& ranked = detection.grasps;
  const std::optional<Grasp> top = ranked.empty() ? std::nullopt : std::optional<Grasp>(ranked.front());
  std::vector<ObjectGrasp> out;
  if (params.variant == GraspVariant::kStage1 || labels.empty()) {
    ObjectGrasp o;
    if (params.variant != GraspVariant::kStage1) o.box = BoxForImage(detection.object_boxes, top);
    const std::optional<Grasp> g = top;
    Decide(g, params.variant, tolerance_deg, o);
    if (!g) o.reason = "the detector found no grasp in the image";
    out.push_back(std::move(o));
    return out;
  }
  GRASPKIT_CHECK_ARG(labels.type() == CV_8UC1 || labels.type() == CV_16UC1 || labels.type() == CV_32SC1,
                     "object labels must be CV_8UC1, CV_16UC1 or CV_32SC1, got type ", labels.type());
  const Instances inst = IndexInstances(labels);
  for (size_t k = 0; k < inst.values.size(); ++k) {
    const int i = static_cast<int>(k) + 1;
    ObjectGrasp o;
    o.label = inst.values[k];
    o.mask_area_px = inst.areas[k];
    o.box = BoxOnInstance(detection.object_boxes, inst.index, i, inst.min_area_boxes[k]);
    const std::optional<Grasp> g = BestGraspOnLabel(ranked, inst.index, i);
    Decide(g, params.variant, tolerance_deg, o);
    if (g && params.variant == GraspVariant::kRefined) Refine(inst, i, tolerance_deg, o);
    if (!g) o.reason = "the detector found no grasp centred on object " + std::to_string(o.label);
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<Grasp> FuseRankedGrasps(const nets::DetectionOutput& detection, const cv::Mat& labels,
                                    double tolerance_deg) {
  GRASPKIT_CHECK_ARG(std::isfinite(tolerance_deg) && tolerance_deg >= 0.0,
                     "the fusion tolerance T must be finite and >= 0 degrees, got ", tolerance_deg);
  GRASPKIT_CHECK_ARG(labels.empty() || labels.type() == CV_8UC1 || labels.type() == CV_16UC1 ||
                         labels.type() == CV_32SC1,
                     "object labels must be CV_8UC1, CV_16UC1 or CV_32SC1, got type ", labels.type());
  std::optional<Instances> inst;
  if (!labels.empty()) inst = IndexInstances(labels);
  // Each instance's box, found once.
  std::map<int, std::optional<RotatedBox>> box_of;
  std::vector<Grasp> fused;
  fused.reserve(detection.grasps.size());
  for (const Grasp& g : detection.grasps) {
    int i = 0;
    if (inst && std::isfinite(g.x) && std::isfinite(g.y)) {
      const long col = std::lround(g.x), row = std::lround(g.y);
      if (col >= 0 && row >= 0 && col < labels.cols && row < labels.rows) {
        i = inst->index.at<std::int32_t>(static_cast<int>(row), static_cast<int>(col));
      }
    }
    std::optional<RotatedBox> box;
    if (i > 0) {
      auto found = box_of.find(i);
      if (found == box_of.end()) {
        found = box_of.emplace(i, BoxOnInstance(detection.object_boxes, inst->index, i, inst->min_area_boxes[i - 1]))
                    .first;
      }
      box = found->second;
    } else {
      box = BoxForImage(detection.object_boxes, g);
    }
    const AngleFusion f = FuseAngles(RadToDeg(g.theta), g.x, g.y, box, tolerance_deg);
    fused.push_back(f.fused ? WithAngleDeg(g, f.theta_deg) : g);
  }
  return fused;
}

std::function<std::optional<Grasp>(const nets::DetectionOutput&, const cv::Mat&)> MakeGraspChooser(
    PipelineParams params, const nets::ModelConfig& model) {
  if (!params.mask_threshold) params.mask_threshold = model.segmentation_threshold;
  return MakeGraspChooser(params, model.angle_bins);
}

std::function<std::optional<Grasp>(const nets::DetectionOutput&, const cv::Mat&)> MakeGraspChooser(
    const PipelineParams& params, int angle_bins) {
  params.Validate();
  GRASPKIT_CHECK_ARG(angle_bins >= 2, "angle bins must be >= 2, got ", angle_bins);
  const double tolerance_deg = 180.0 / angle_bins;
  return [params, tolerance_deg](const nets::DetectionOutput& detection,
                                 const cv::Mat& /*bgr*/) -> std::optional<Grasp> {
    nets::DetectionOutput d = detection;  // headers and lists: cheap
    d.object_boxes = SuppressOverlappingBoxes(std::move(d.object_boxes), params.object_box_nms_iou);
    const cv::Mat labels =
        params.variant != GraspVariant::kStage1 ? ObjectLabelsFromDetection(d, params) : cv::Mat();
    std::optional<Grasp> best;
    for (const ObjectGrasp& o : SelectObjectGrasps(d, labels, params, tolerance_deg)) {
      if (o.grasp && (!best || o.grasp->score > best->score)) best = o.grasp;
    }
    return best;
  };
}

}  // namespace graspkit
