#pragma once
/// @file
/// Typed parameters of the detector's training (SPEC §5): the optimiser, the schedule, the data
/// augmentation and the stage-2 loss weights, with strict JSON serialisation (as the model's,
/// model_config.h); and the training recipe, the pair of both that a checkpoint carries and
/// `graspkit train --config` reads.
///
/// This header does not include LibTorch: the command line and other layers use it freely.

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "graspkit/nets/model_config.h"

namespace graspkit::nets {
/// Data augmentation (SPEC §5: rotation, flip, translation, brightness, contrast, colour; and
/// scale). The same affine map moves the pixels and the grasp labels.
struct AugmentConfig {
  bool enabled = true;
  double rotation_deg = 180.0;     ///< Uniform in ±this. @pre ≥ 0.
  double scale_min = 0.8;          ///< Uniform scale factor on top of the letterbox fit. @pre > 0.
  double scale_max = 1.2;          ///< @pre ≥ scale_min.
  double translation = 0.15;       ///< Uniform shift in ±this × canvas size. @pre ≥ 0.
  double flip_probability = 0.5;   ///< Horizontal mirror. @pre in [0, 1].
  double brightness = 0.15;        ///< Additive shift in ±this × 255. @pre ≥ 0.
  double contrast = 0.2;           ///< Contrast factor in 1 ± this. @pre in [0, 1).
  double colour = 0.1;             ///< Per-channel gain in 1 ± this. @pre in [0, 1).

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Learning-rate schedule after the linear warm-up.
enum class LrSchedule { kCosine, kStep, kConstant };
LrSchedule ParseLrSchedule(const std::string& name);  ///< "cosine" | "step" | "constant".
std::string ToString(LrSchedule s);

/// Training parameters (SPEC §5: SGD, lr 0.01, momentum 0.9, weight decay 1e-4, batch 12).
struct TrainConfig {
  int epochs = 30;               ///< @pre ≥ 1.
  int batch_size = 12;           ///< Images per optimiser step, all ranks together. @pre ≥ 1.
  /// Gradient accumulation: each step sums this many micro-batches of batch_size / accumulate_steps
  /// images (one backward each) before the optimiser step (train.h). Absent in older files: 1.
  /// @pre ≥ 1, and it divides batch_size (× WORLD_SIZE when data-parallel; checked by TrainDetector).
  int accumulate_steps = 1;
  double lr = 0.01;              ///< Peak learning rate. @pre > 0.
  double momentum = 0.9;         ///< @pre in [0, 1).
  double weight_decay = 1e-4;    ///< @pre ≥ 0.
  int warmup_iters = 200;        ///< Linear warm-up from lr·warmup_factor. @pre ≥ 0.
  double warmup_factor = 0.001;  ///< @pre in (0, 1].
  LrSchedule schedule = LrSchedule::kCosine;
  std::vector<double> lr_steps{0.7, 0.9};  ///< kStep: fractions of the run where lr ×= lr_gamma.
  double lr_gamma = 0.1;
  double clip_grad_norm = 10.0;  ///< Gradient norm clip; 0 = off. @pre ≥ 0.
  std::uint64_t seed = 0;
  int threads = 2;               ///< Intra-op threads (process-wide). @pre ≥ 1.
  std::string device = "cpu";    ///< "cpu", "cuda" or "cuda:N".
  int checkpoint_every_iters = 25;  ///< Also at the end of every epoch; 0 = only then. @pre ≥ 0.
  int monitor_every_epochs = 1;     ///< Accuracy on the monitor images every N epochs. @pre ≥ 1.
  double max_minutes = 0.0;         ///< Stop (with a checkpoint) after this wall time; 0 = no limit.
  AugmentConfig augment;
  /// Stage-2 loss weights (absent in older checkpoints: these defaults). Images without object
  /// masks (LabeledImage::object_labels empty) add no stage-2 loss whatever the weight.
  double segmentation_weight = 1.0;  ///< Per-pixel BCE of the segmentation branch. @pre ≥ 0.
  double center_weight = 1.0;        ///< R-CenterNet heatmap focal loss + box terms. @pre ≥ 0.
  /// A graspkit checkpoint whose weights start the run instead of random ones (fine-tuning, e.g.
  /// after pre-training on synthetic scenes); its architecture must be the model's. The optimiser,
  /// schedule and epoch count start afresh. Empty: random initial weights. A resumed run ignores
  /// it (its own checkpoint holds the weights).
  std::string init_weights;
  /// torchvision ResNet weights (a Python `torch.save(model.state_dict(), F)` file, e.g.
  /// ImageNet's) that replace the backbone's random initial weights; the pyramid and heads stay
  /// random. @pre backbone_width 1 and ImageNet's pixel_mean/pixel_std (docs/detector.md); not
  /// together with init_weights (which already holds a whole model). Empty: none. A resumed run
  /// ignores it.
  std::string backbone_weights;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Strict JSON, as ModelConfig's: `FromJson` functions throw DataError naming the missing /
/// unknown / bad key, prefixed with `what`, and validate the result.
nlohmann::json ToJson(const AugmentConfig& c);
AugmentConfig AugmentConfigFromJson(const nlohmann::json& j, const std::string& what = "augment config");
nlohmann::json ToJson(const TrainConfig& c);
TrainConfig TrainConfigFromJson(const nlohmann::json& j, const std::string& what = "train config");

/// A training recipe: the architecture and its training, as `graspkit train --print-config` writes
/// it and `--config` reads it: {"model": {...}, "train": {...}}.
struct TrainRecipe {
  ModelConfig model;
  TrainConfig train;
};
nlohmann::json ToJson(const TrainRecipe& recipe);
/// `base` with the keys `j` gives: either part may be absent, and a part may give any of its keys
/// ("augment" too), the others keeping `base`'s values; the result is validated.
/// @throws DataError naming `what` and the key for an unknown key (strict, as every config file),
///   a value of the wrong type or out of range.
TrainRecipe TrainRecipeFromJson(const nlohmann::json& j, const std::string& what, const TrainRecipe& base = {});

/// The training settings a user gives over a recipe (`graspkit train --epochs ...` over
/// `--config`), as ModelOverrides are the architecture's; unset: the recipe's value.
struct TrainOverrides {
  std::optional<int> epochs;
  std::optional<std::string> init_weights;  ///< A checkpoint to start from (fine-tuning).
  std::optional<std::string> device;        ///< "cpu", "cuda" or "cuda:N".
  std::optional<int> threads;
  std::optional<int> accumulate_steps;
};

/// `base` with `overrides` applied, validated.
/// @throws std::invalid_argument naming the first field TrainConfig::Validate rejects.
TrainConfig ApplyTrainOverrides(TrainConfig base, const TrainOverrides& overrides);

/// Removes the optional keys whose value is what their absence means from a train
/// configuration's JSON (as EraseAbsentDefaultsOfModel, model_config.h).
void EraseAbsentDefaultsOfTrain(nlohmann::json& train_json);

}  // namespace graspkit::nets
