#include "graspkit/nets/model_config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "graspkit/config/strict_json.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"

namespace graspkit::nets {
namespace {

constexpr int kMaxInputSide = 4096;  // px: 4× the paper's 640×480 frames, and more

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
  v("head_multi_label_angles", c.head_multi_label_angles, false);
}
template <typename V>
void VisitOptionalFields(TrainConfig& c, V&& v) {
  v("segmentation_weight", c.segmentation_weight, 1.0);
  v("center_weight", c.center_weight, 1.0);
  v("init_weights", c.init_weights, std::string());
  v("backbone_weights", c.backbone_weights, std::string());
  v("accumulate_steps", c.accumulate_steps, 1);
}
template <typename V>
void VisitOptionalFields(AugmentConfig&, V&&) {}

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

template <typename V>
void VisitFields(AugmentConfig& c, V&& v) {
  v("enabled", c.enabled);
  v("rotation_deg", c.rotation_deg);
  v("scale_min", c.scale_min);
  v("scale_max", c.scale_max);
  v("translation", c.translation);
  v("flip_probability", c.flip_probability);
  v("brightness", c.brightness);
  v("contrast", c.contrast);
  v("colour", c.colour);
}

template <typename V>
void VisitFields(TrainConfig& c, V&& v) {
  v("epochs", c.epochs);
  v("batch_size", c.batch_size);
  v("lr", c.lr);
  v("momentum", c.momentum);
  v("weight_decay", c.weight_decay);
  v("warmup_iters", c.warmup_iters);
  v("warmup_factor", c.warmup_factor);
  v("schedule", c.schedule);
  v("lr_steps", c.lr_steps);
  v("lr_gamma", c.lr_gamma);
  v("clip_grad_norm", c.clip_grad_norm);
  v("seed", c.seed);
  v("threads", c.threads);
  v("device", c.device);
  v("checkpoint_every_iters", c.checkpoint_every_iters);
  v("monitor_every_epochs", c.monitor_every_epochs);
  v("max_minutes", c.max_minutes);
  v("augment", c.augment);
}

// --- values <-> JSON ---
nlohmann::json ValueToJson(int v) { return v; }
nlohmann::json ValueToJson(std::uint64_t v) { return v; }
nlohmann::json ValueToJson(double v) { return v; }
nlohmann::json ValueToJson(bool v) { return v; }
nlohmann::json ValueToJson(const std::string& v) { return v; }
nlohmann::json ValueToJson(const std::vector<double>& v) { return v; }
nlohmann::json ValueToJson(PyramidKind v) { return ToString(v); }
nlohmann::json ValueToJson(LrSchedule v) { return ToString(v); }
nlohmann::json ValueToJson(const AugmentConfig& v) { return ToJson(v); }

// Reads one field through the strict-JSON engine; an absent key leaves the default for
// Finish() to report.
template <typename T>
void ReadField(config::ObjectReader& r, const char* key, T& v) {
  r.Read(key, v);
}
void ReadField(config::ObjectReader& r, const char* key, PyramidKind& v) {
  if (const nlohmann::json* j = r.Find(key)) v = config::AsEnum(*j, r.Where(key), ParsePyramidKind);
}
void ReadField(config::ObjectReader& r, const char* key, LrSchedule& v) {
  if (const nlohmann::json* j = r.Find(key)) v = config::AsEnum(*j, r.Where(key), ParseLrSchedule);
}
void ReadField(config::ObjectReader& r, const char* key, AugmentConfig& v) {
  if (const nlohmann::json* j = r.Find(key)) v = AugmentConfigFromJson(*j, r.Where(key));
}

template <typename T>
nlohmann::json StructToJson(const T& c) {
  nlohmann::json j = nlohmann::json::object();
  T copy = c;
  VisitFields(copy, [&](const char* key, auto& value) { j[key] = ValueToJson(value); });
  VisitOptionalFields(copy, [&](const char* key, auto& value, auto) { j[key] = ValueToJson(value); });
  return j;
}

// Keys of levers removed after measurement (docs/experiments/not-kept.md). A file written before
// keeps loading while such a key holds the value that meant "off"; any other value is refused,
// naming the key, since the model would no longer run as it was measured.
struct RetiredKey {
  const char* key;
  const char* lever;
  nlohmann::json off;
};
template <typename T>
std::vector<RetiredKey> RetiredKeys() {
  return {};
}
template <>
std::vector<RetiredKey> RetiredKeys<ModelConfig>() {
  return {
      {"head_box_voting_iou", "box voting", 0.0},
      {"head_quality", "IoU-aware ranking (the grasp head's quality logit)", false},
      {"quality_power", "IoU-aware ranking", 1.0},
  };
}

template <typename T>
void ReadRetiredKeys(config::ObjectReader& r) {
  for (const RetiredKey& k : RetiredKeys<T>()) {
    const nlohmann::json* j = r.Find(k.key, config::ObjectReader::kOptional);
    if (j != nullptr && *j != k.off) {
      throw DataError(r.Where(k.key) + " is " + config::Summarize(*j) + ", but " + k.lever +
                      " was removed (docs/experiments/not-kept.md); only " + k.off.dump() + " (off) still loads");
    }
  }
}

template <typename T>
T StructFromJson(const nlohmann::json& j, const std::string& what) {
  config::ObjectReader r(j, what);
  T c;
  ReadRetiredKeys<T>(r);
  VisitFields(c, [&](const char* key, auto& value) { ReadField(r, key, value); });
  VisitOptionalFields(c, [&](const char* key, auto& value, auto absent) {
    value = absent;
    r.Read(key, value, config::ObjectReader::kOptional);
  });
  r.Finish();
  try {
    c.Validate();
  } catch (const std::invalid_argument& e) {
    throw DataError(what + ": " + e.what());
  }
  return c;
}

std::string Join(const std::vector<double>& v) {
  std::ostringstream os;
  os << "[";
  for (size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  os << "]";
  return os.str();
}

void CheckPositiveList(const std::vector<double>& v, size_t size, const char* name) {
  if (size > 0) {
    GRASPKIT_CHECK_ARG(v.size() == size, name, ": expected ", size, " values, got ", v.size(), " (", Join(v), ")");
  }
  GRASPKIT_CHECK_ARG(!v.empty(), name, ": expected at least one value");
  for (double x : v) GRASPKIT_CHECK_ARG(std::isfinite(x) && x > 0, name, ": expected values > 0, got ", Join(v));
}

void CheckFraction(double v, const char* name) {
  GRASPKIT_CHECK_ARG(v >= 0 && v <= 1, name, ": expected a value in [0, 1], got ", v);
}

}  // namespace

PyramidKind ParsePyramidKind(const std::string& name) {
  if (name == "fpn") return PyramidKind::kFpn;
  if (name == "afpn") return PyramidKind::kAfpn;
  throw std::invalid_argument("pyramid: expected \"fpn\" or \"afpn\", got \"" + name + "\"");
}

std::string ToString(PyramidKind kind) { return kind == PyramidKind::kFpn ? "fpn" : "afpn"; }

LrSchedule ParseLrSchedule(const std::string& name) {
  if (name == "cosine") return LrSchedule::kCosine;
  if (name == "step") return LrSchedule::kStep;
  if (name == "constant") return LrSchedule::kConstant;
  throw std::invalid_argument("schedule: expected \"cosine\", \"step\" or \"constant\", got \"" + name + "\"");
}

std::string ToString(LrSchedule s) {
  switch (s) {
    case LrSchedule::kCosine:
      return "cosine";
    case LrSchedule::kStep:
      return "step";
    case LrSchedule::kConstant:
      break;
  }
  return "constant";
}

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

void AugmentConfig::Validate() const {
  GRASPKIT_CHECK_ARG(rotation_deg >= 0 && rotation_deg <= 180, "augment.rotation_deg: expected 0..180, got ",
                     rotation_deg);
  GRASPKIT_CHECK_ARG(scale_min > 0 && scale_max >= scale_min && std::isfinite(scale_max),
                     "augment.scale_min/scale_max: expected 0 < min ≤ max, got ", scale_min, "/", scale_max);
  GRASPKIT_CHECK_ARG(translation >= 0 && translation <= 0.5, "augment.translation: expected 0..0.5, got ",
                     translation);
  CheckFraction(flip_probability, "augment.flip_probability");
  GRASPKIT_CHECK_ARG(brightness >= 0 && brightness <= 1, "augment.brightness: expected 0..1, got ", brightness);
  GRASPKIT_CHECK_ARG(contrast >= 0 && contrast < 1, "augment.contrast: expected [0, 1), got ", contrast);
  GRASPKIT_CHECK_ARG(colour >= 0 && colour < 1, "augment.colour: expected [0, 1), got ", colour);
}

void TrainConfig::Validate() const {
  GRASPKIT_CHECK_ARG(epochs >= 1, "epochs: expected ≥ 1, got ", epochs);
  GRASPKIT_CHECK_ARG(batch_size >= 1, "batch_size: expected ≥ 1, got ", batch_size);
  GRASPKIT_CHECK_ARG(accumulate_steps >= 1 && batch_size % accumulate_steps == 0,
                     "accumulate_steps: expected a divisor of batch_size ", batch_size, ", got ", accumulate_steps);
  GRASPKIT_CHECK_ARG(std::isfinite(lr) && lr > 0, "lr: expected > 0, got ", lr);
  GRASPKIT_CHECK_ARG(momentum >= 0 && momentum < 1, "momentum: expected [0, 1), got ", momentum);
  GRASPKIT_CHECK_ARG(weight_decay >= 0, "weight_decay: expected ≥ 0, got ", weight_decay);
  GRASPKIT_CHECK_ARG(warmup_iters >= 0, "warmup_iters: expected ≥ 0, got ", warmup_iters);
  GRASPKIT_CHECK_ARG(warmup_factor > 0 && warmup_factor <= 1, "warmup_factor: expected (0, 1], got ", warmup_factor);
  for (double s : lr_steps) {
    GRASPKIT_CHECK_ARG(s > 0 && s < 1, "lr_steps: expected fractions in (0, 1), got ", Join(lr_steps));
  }
  GRASPKIT_CHECK_ARG(lr_gamma > 0 && lr_gamma <= 1, "lr_gamma: expected (0, 1], got ", lr_gamma);
  GRASPKIT_CHECK_ARG(clip_grad_norm >= 0, "clip_grad_norm: expected ≥ 0, got ", clip_grad_norm);
  GRASPKIT_CHECK_ARG(threads >= 1 && threads <= 256, "threads: expected 1..256, got ", threads);
  GRASPKIT_CHECK_ARG(device == "cpu" || device.rfind("cuda", 0) == 0,
                     "device: expected \"cpu\", \"cuda\" or \"cuda:N\", got \"", device, "\"");
  GRASPKIT_CHECK_ARG(checkpoint_every_iters >= 0, "checkpoint_every_iters: expected ≥ 0, got ",
                     checkpoint_every_iters);
  GRASPKIT_CHECK_ARG(monitor_every_epochs >= 1, "monitor_every_epochs: expected ≥ 1, got ", monitor_every_epochs);
  GRASPKIT_CHECK_ARG(max_minutes >= 0, "max_minutes: expected ≥ 0, got ", max_minutes);
  GRASPKIT_CHECK_ARG(std::isfinite(segmentation_weight) && segmentation_weight >= 0,
                     "segmentation_weight: expected ≥ 0, got ", segmentation_weight);
  GRASPKIT_CHECK_ARG(std::isfinite(center_weight) && center_weight >= 0, "center_weight: expected ≥ 0, got ",
                     center_weight);
  GRASPKIT_CHECK_ARG(init_weights.empty() || backbone_weights.empty(),
                     "init_weights and backbone_weights: give one (an init checkpoint already holds the backbone), "
                     "got \"", init_weights, "\" and \"", backbone_weights, "\"");
  augment.Validate();
}

nlohmann::json ToJson(const ModelConfig& c) { return StructToJson(c); }
ModelConfig ModelConfigFromJson(const nlohmann::json& j, const std::string& what) {
  return StructFromJson<ModelConfig>(j, what);
}
nlohmann::json ToJson(const AugmentConfig& c) { return StructToJson(c); }
AugmentConfig AugmentConfigFromJson(const nlohmann::json& j, const std::string& what) {
  return StructFromJson<AugmentConfig>(j, what);
}
nlohmann::json ToJson(const TrainConfig& c) { return StructToJson(c); }
TrainConfig TrainConfigFromJson(const nlohmann::json& j, const std::string& what) {
  return StructFromJson<TrainConfig>(j, what);
}

nlohmann::json ToJson(const TrainRecipe& r) { return {{"model", ToJson(r.model)}, {"train", ToJson(r.train)}}; }

namespace {
// `over`'s keys written onto `base` (objects one level down merged the same way), for the strict
// reader to check: an unknown key stays unknown.
nlohmann::json Overlay(nlohmann::json base, const nlohmann::json& over, const std::string& where) {
  if (!over.is_object()) throw DataError(where + " must be a JSON object, got " + config::Summarize(over));
  for (const auto& [key, value] : over.items()) {
    if (base.contains(key) && base[key].is_object() && value.is_object()) {
      base[key] = Overlay(base[key], value, where + "." + key);
    } else {
      base[key] = value;
    }
  }
  return base;
}
}  // namespace

TrainRecipe TrainRecipeFromJson(const nlohmann::json& j, const std::string& what, const TrainRecipe& base) {
  config::ObjectReader r(j, what);
  TrainRecipe out = base;
  if (const nlohmann::json* m = r.Find("model", config::ObjectReader::kOptional)) {
    out.model = ModelConfigFromJson(Overlay(ToJson(base.model), *m, r.Where("model")), what + ": model");
  }
  if (const nlohmann::json* t = r.Find("train", config::ObjectReader::kOptional)) {
    out.train = TrainConfigFromJson(Overlay(ToJson(base.train), *t, r.Where("train")), what + ": train");
  }
  r.Finish();
  return out;
}

namespace {
template <typename T>
void EraseAbsentDefaults(nlohmann::json& j) {
  if (!j.is_object()) return;
  T c;
  VisitOptionalFields(c, [&](const char* key, auto&, auto absent) {
    if (j.contains(key) && j.at(key) == ValueToJson(absent)) j.erase(key);
  });
  for (const RetiredKey& k : RetiredKeys<T>()) {
    if (j.contains(k.key) && j.at(k.key) == k.off) j.erase(k.key);
  }
}
}  // namespace

void EraseAbsentDefaultsOfModel(nlohmann::json& model_json) { EraseAbsentDefaults<ModelConfig>(model_json); }
void EraseAbsentDefaultsOfTrain(nlohmann::json& train_json) { EraseAbsentDefaults<TrainConfig>(train_json); }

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
  if (o.angle_targets) {
    GRASPKIT_CHECK_ARG(*o.angle_targets == "single" || *o.angle_targets == "multi",
                       "--angle-targets: expected single or multi, got \"", *o.angle_targets, "\"");
    c.head_multi_label_angles = *o.angle_targets == "multi";
  }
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
