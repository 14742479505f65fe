#include "graspkit/nets/train_config.h"

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "graspkit/config/strict_json.h"
#include "graspkit/core/error.h"
#include "nets/config_fields.h"

namespace graspkit::nets {
namespace config_fields {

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

}  // namespace config_fields

using config_fields::CheckFraction;
using config_fields::Join;
using config_fields::StructFromJson;
using config_fields::StructToJson;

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

TrainConfig ApplyTrainOverrides(TrainConfig c, const TrainOverrides& o) {
  if (o.epochs) c.epochs = *o.epochs;
  if (o.init_weights) c.init_weights = *o.init_weights;
  if (o.device) c.device = *o.device;
  if (o.threads) c.threads = *o.threads;
  if (o.accumulate_steps) c.accumulate_steps = *o.accumulate_steps;
  c.Validate();
  return c;
}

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

void EraseAbsentDefaultsOfTrain(nlohmann::json& train_json) {
  config_fields::EraseAbsentDefaults<TrainConfig>(train_json);
}

}  // namespace graspkit::nets
