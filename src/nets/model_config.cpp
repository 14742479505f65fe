#include "graspkit/nets/model_config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "graspkit/config/strict_json.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "nets/config_fields.h"

namespace graspkit::nets {
namespace {

constexpr int kMaxInputSide = 4096;  // px: 4× the paper's 640×480 frames, and more

}  // namespace

namespace config_fields {

// Every struct lists its fields once, in VisitFields; JSON reading, writing and comparing are
// written once over that list.
template <typename V>
void VisitArchitecture(ModelConfig& c, V&& v) {
  v("backbone_depth", c.backbone_depth);
  v("backbone_width", c.backbone_width);
  v("pyramid", c.pyramid);
  v("pyramid_channels", c.pyramid_channels);
  v("attention_channels", c.attention_channels);
  v("angle_bins", c.angle_bins);
  v("anchor_sizes", c.anchor_sizes);
  v("anchor_ratios", c.anchor_ratios);
  v("head_hidden", c.head_hidden);
  v("roi_size", c.roi_size);
}

// The stage-2 architecture fields: compared like the others, but optional in JSON (a checkpoint
// written before stage 2 has none of them, and loads as stage 1 alone).
template <typename V>
void VisitStage2Architecture(ModelConfig& c, V&& v) {
  v("segmentation_channels", c.segmentation_channels);
  v("center_channels", c.center_channels);
  v("center_backbone_channels", c.center_backbone_channels);
}

// Optional keys: absent means the value given here (not the struct's default).
template <typename V>
void VisitOptionalFields(ModelConfig& c, V&& v) {
  v("segmentation_channels", c.segmentation_channels, 0);
  v("center_channels", c.center_channels, 0);
  v("center_backbone_channels", c.center_backbone_channels, 0);
  v("segmentation_threshold", c.segmentation_threshold, 0.5);
  v("center_max_objects", c.center_max_objects, 16);
  v("center_score_threshold", c.center_score_threshold, 0.3);
}

template <typename V>
void VisitFields(ModelConfig& c, V&& v) {
  VisitArchitecture(c, v);
  v("input_width", c.input_width);
  v("input_height", c.input_height);
  v("roi_sampling_ratio", c.roi_sampling_ratio);
  v("roi_canonical_size", c.roi_canonical_size);
  v("roi_context", c.roi_context);
  v("pixel_mean", c.pixel_mean);
  v("pixel_std", c.pixel_std);
  v("rpn_fg_iou", c.rpn_fg_iou);
  v("rpn_bg_iou", c.rpn_bg_iou);
  v("rpn_batch_per_image", c.rpn_batch_per_image);
  v("rpn_positive_fraction", c.rpn_positive_fraction);
  v("rpn_pre_nms_train", c.rpn_pre_nms_train);
  v("rpn_post_nms_train", c.rpn_post_nms_train);
  v("rpn_pre_nms_test", c.rpn_pre_nms_test);
  v("rpn_post_nms_test", c.rpn_post_nms_test);
  v("rpn_nms_iou", c.rpn_nms_iou);
  v("min_box_size", c.min_box_size);
  v("head_fg_iou", c.head_fg_iou);
  v("head_batch_per_image", c.head_batch_per_image);
  v("head_positive_fraction", c.head_positive_fraction);
  v("head_nms_iou", c.head_nms_iou);
  v("head_score_threshold", c.head_score_threshold);
  v("detections_per_image", c.detections_per_image);
}

template <>
std::vector<RetiredKey> RetiredKeys<ModelConfig>() {
  return {
      {"head_box_voting_iou", "box voting", 0.0},
      {"head_quality", "IoU-aware ranking (the grasp head's quality logit)", false},
      {"quality_power", "IoU-aware ranking", 1.0},
      {"head_multi_label_angles", "multi-label angle targets", false},
      {"head_bin_quality", "per-bin quality ranking", false},
      {"bin_quality_power", "per-bin quality ranking", 1.0},
      {"bin_quality_weight", "per-bin quality ranking", 1.0},
  };
}

}  // namespace config_fields

using config_fields::CheckFraction;
using config_fields::CheckPositiveList;
using config_fields::StructFromJson;
using config_fields::StructToJson;
using config_fields::ValueToJson;
using config_fields::VisitArchitecture;
using config_fields::VisitStage2Architecture;

PyramidKind ParsePyramidKind(const std::string& name) {
  if (name == "fpn") return PyramidKind::kFpn;
  if (name == "afpn") return PyramidKind::kAfpn;
  throw std::invalid_argument("pyramid: expected \"fpn\" or \"afpn\", got \"" + name + "\"");
}

std::string ToString(PyramidKind kind) { return kind == PyramidKind::kFpn ? "fpn" : "afpn"; }

void ModelConfig::Validate() const {
  GRASPKIT_CHECK_ARG(backbone_depth == 18 || backbone_depth == 34 || backbone_depth == 50 || backbone_depth == 101,
                     "backbone_depth: expected 18, 34, 50 or 101, got ", backbone_depth);
  GRASPKIT_CHECK_ARG(std::isfinite(backbone_width) && backbone_width > 0 && backbone_width <= 4,
                     "backbone_width: expected a value in (0, 4], got ", backbone_width);
  GRASPKIT_CHECK_ARG(pyramid_channels >= 8 && pyramid_channels <= 4096, "pyramid_channels: expected 8..4096, got ",
                     pyramid_channels);
  GRASPKIT_CHECK_ARG(attention_channels >= 1, "attention_channels: expected ≥ 1, got ", attention_channels);
  // The upper bound keeps a mistyped size from reaching OpenCV's and LibTorch's allocators.
  GRASPKIT_CHECK_ARG(input_width >= 64 && input_width <= kMaxInputSide && input_width % 16 == 0,
                     "input_width: expected a multiple of 16 in [64, ", kMaxInputSide, "], got ", input_width);
  GRASPKIT_CHECK_ARG(input_height >= 64 && input_height <= kMaxInputSide && input_height % 16 == 0,
                     "input_height: expected a multiple of 16 in [64, ", kMaxInputSide, "], got ", input_height);
  GRASPKIT_CHECK_ARG(angle_bins >= 2 && angle_bins <= 180, "angle_bins: expected 2..180, got ", angle_bins);
  CheckPositiveList(anchor_sizes, 4, "anchor_sizes");
  CheckPositiveList(anchor_ratios, 0, "anchor_ratios");
  GRASPKIT_CHECK_ARG(head_hidden >= 8 && head_hidden <= 16384, "head_hidden: expected 8..16384, got ", head_hidden);
  GRASPKIT_CHECK_ARG(roi_size >= 1 && roi_size <= 32, "roi_size: expected 1..32, got ", roi_size);
  GRASPKIT_CHECK_ARG(roi_sampling_ratio >= 1 && roi_sampling_ratio <= 8, "roi_sampling_ratio: expected 1..8, got ",
                     roi_sampling_ratio);
  GRASPKIT_CHECK_ARG(std::isfinite(roi_canonical_size) && roi_canonical_size > 0,
                     "roi_canonical_size: expected > 0, got ", roi_canonical_size);
  GRASPKIT_CHECK_ARG(roi_context == 0 || (roi_context >= 1 && roi_context <= 4),
                     "roi_context: expected 0 or a value in [1, 4], got ", roi_context);
  CheckPositiveList(pixel_std, 3, "pixel_std");
  GRASPKIT_CHECK_ARG(pixel_mean.size() == 3, "pixel_mean: expected 3 values, got ", pixel_mean.size());
  CheckFraction(rpn_fg_iou, "rpn_fg_iou");
  CheckFraction(rpn_bg_iou, "rpn_bg_iou");
  GRASPKIT_CHECK_ARG(rpn_bg_iou <= rpn_fg_iou, "rpn_bg_iou: expected ≤ rpn_fg_iou (", rpn_fg_iou, "), got ",
                     rpn_bg_iou);
  GRASPKIT_CHECK_ARG(rpn_batch_per_image >= 1, "rpn_batch_per_image: expected ≥ 1, got ", rpn_batch_per_image);
  CheckFraction(rpn_positive_fraction, "rpn_positive_fraction");
  GRASPKIT_CHECK_ARG(rpn_pre_nms_train >= 1 && rpn_post_nms_train >= 1 && rpn_pre_nms_test >= 1 &&
                         rpn_post_nms_test >= 1,
                     "rpn_pre/post_nms_train/test: expected ≥ 1, got ", rpn_pre_nms_train, "/", rpn_post_nms_train,
                     "/", rpn_pre_nms_test, "/", rpn_post_nms_test);
  CheckFraction(rpn_nms_iou, "rpn_nms_iou");
  GRASPKIT_CHECK_ARG(min_box_size >= 0, "min_box_size: expected ≥ 0, got ", min_box_size);
  CheckFraction(head_fg_iou, "head_fg_iou");
  GRASPKIT_CHECK_ARG(head_batch_per_image >= 1, "head_batch_per_image: expected ≥ 1, got ", head_batch_per_image);
  CheckFraction(head_positive_fraction, "head_positive_fraction");
  CheckFraction(head_nms_iou, "head_nms_iou");
  CheckFraction(head_score_threshold, "head_score_threshold");
  GRASPKIT_CHECK_ARG(detections_per_image >= 1, "detections_per_image: expected ≥ 1, got ", detections_per_image);
  GRASPKIT_CHECK_ARG(segmentation_channels == 0 || (segmentation_channels >= 4 && segmentation_channels <= 1024),
                     "segmentation_channels: expected 0 or 4..1024, got ", segmentation_channels);
  GRASPKIT_CHECK_ARG(center_channels == 0 || (center_channels >= 4 && center_channels <= 1024),
                     "center_channels: expected 0 or 4..1024, got ", center_channels);
  GRASPKIT_CHECK_ARG(center_backbone_channels == 0 || (center_backbone_channels >= 8 && center_backbone_channels <= 1024),
                     "center_backbone_channels: expected 0 or 8..1024, got ", center_backbone_channels);
  GRASPKIT_CHECK_ARG(center_backbone_channels == 0 || center_channels > 0,
                     "center_backbone_channels: ", center_backbone_channels,
                     " needs the R-CenterNet head (center_channels > 0)");
  GRASPKIT_CHECK_ARG(segmentation_threshold > 0 && segmentation_threshold < 1,
                     "segmentation_threshold: expected (0, 1), got ", segmentation_threshold);
  GRASPKIT_CHECK_ARG(center_max_objects >= 1, "center_max_objects: expected ≥ 1, got ", center_max_objects);
  GRASPKIT_CHECK_ARG(center_score_threshold > 0 && center_score_threshold < 1,
                     "center_score_threshold: expected (0, 1), got ", center_score_threshold);
}

ModelConfig CpuModelConfig() { return ModelConfig{}; }

ModelConfig PaperModelConfig() {
  ModelConfig c;
  c.backbone_depth = 101;
  c.backbone_width = 1.0;
  c.pyramid = PyramidKind::kAfpn;
  c.pyramid_channels = 256;
  c.attention_channels = 128;
  c.input_width = 640;
  c.input_height = 480;
  c.anchor_sizes = {32.0, 64.0, 128.0, 256.0};
  c.roi_canonical_size = 128.0;
  c.head_hidden = 1024;
  c.rpn_pre_nms_train = 2000;
  c.rpn_post_nms_train = 2000;
  c.rpn_pre_nms_test = 1000;
  c.rpn_post_nms_test = 1000;
  c.head_batch_per_image = 512;
  c.head_positive_fraction = 0.25;  // torchvision's / Detectron's
  c.roi_context = 0.0;              // Chu et al. pool the box itself
  c.segmentation_channels = 128;
  c.center_channels = 128;
  return c;
}

ModelConfig ModelPreset(const std::string& name) {
  if (name == "cpu") return CpuModelConfig();
  if (name == "paper") return PaperModelConfig();
  throw std::invalid_argument("preset: expected \"cpu\" or \"paper\", got \"" + name + "\"");
}

nlohmann::json ToJson(const ModelConfig& c) { return StructToJson(c); }
ModelConfig ModelConfigFromJson(const nlohmann::json& j, const std::string& what) {
  return StructFromJson<ModelConfig>(j, what);
}

void EraseAbsentDefaultsOfModel(nlohmann::json& model_json) {
  config_fields::EraseAbsentDefaults<ModelConfig>(model_json);
}

std::vector<std::string> ArchitectureDifferences(const ModelConfig& a, const ModelConfig& b) {
  nlohmann::json ja = nlohmann::json::object(), jb = nlohmann::json::object();
  ModelConfig ca = a, cb = b;
  VisitArchitecture(ca, [&](const char* key, auto& value) { ja[key] = ValueToJson(value); });
  VisitArchitecture(cb, [&](const char* key, auto& value) { jb[key] = ValueToJson(value); });
  VisitStage2Architecture(ca, [&](const char* key, auto& value) { ja[key] = ValueToJson(value); });
  VisitStage2Architecture(cb, [&](const char* key, auto& value) { jb[key] = ValueToJson(value); });
  std::vector<std::string> diffs;
  for (const auto& item : ja.items()) {
    if (item.value() != jb.at(item.key())) {
      diffs.push_back(item.key() + ": " + config::Summarize(item.value()) + " vs " +
                      config::Summarize(jb.at(item.key())));
    }
  }
  return diffs;
}

int AngleToBin(double theta_rad, int bins) {
  const double t = WrapHalfPi(theta_rad) + kPi / 2.0;  // [0, π)
  const int b = static_cast<int>(std::floor(t / (kPi / bins)));
  return std::clamp(b, 0, bins - 1);
}

double BinToAngle(int bin, int bins) { return -kPi / 2.0 + (bin + 0.5) * kPi / bins; }

ModelConfig ApplyModelOverrides(ModelConfig c, const ModelOverrides& o) {
  if (o.backbone_depth) c.backbone_depth = *o.backbone_depth;
  if (o.backbone_width) c.backbone_width = *o.backbone_width;
  if (o.pyramid) c.pyramid = ParsePyramidKind(*o.pyramid);
  if (o.pyramid_channels) {
    c.pyramid_channels = *o.pyramid_channels;
    c.attention_channels = std::max(1, *o.pyramid_channels / 2);
  }
  if (o.head_hidden) c.head_hidden = *o.head_hidden;
  if (o.segmentation_channels) c.segmentation_channels = *o.segmentation_channels;
  if (o.center_channels) c.center_channels = *o.center_channels;
  if (o.center_backbone_channels) c.center_backbone_channels = *o.center_backbone_channels;
  if (o.input) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    GRASPKIT_CHECK_ARG(std::sscanf(o.input->c_str(), "%d%c%d%c", &w, &x, &h, &extra) == 3 && (x == 'x' || x == 'X'),
                       "--input expects WIDTHxHEIGHT in pixels (e.g. 320x240), got \"", *o.input, "\"");
    c.input_width = w;
    c.input_height = h;
  }
  c.Validate();
  return c;
}

}  // namespace graspkit::nets
