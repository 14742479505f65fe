#pragma once
/// @file
/// `graspkit train` as one call: the Cornell folders read, the stage-2 heads' object masks
/// attached, the monitor set split off, TrainDetector, and the model exported when finished.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/distributed.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train_config.h"
#include "graspkit/nets/train.h"

namespace graspkit::nets {

/// What RunTraining trains and writes. The caller checks the output paths (and the weights files,
/// CheckInitWeights and CheckBackboneWeights) before: they are its to name.
struct TrainRunParams {
  std::vector<std::string> data;  ///< Cornell folders, full layout or flat crops; all train. @pre not empty.
  TrainRecipe recipe;             ///< The architecture and its training. @pre both validate.
  std::filesystem::path out = "graspkit-model.pt";  ///< The checkpoint, also the resume point.
  bool resume = false;                              ///< Continue from `out` when it exists.
  std::filesystem::path export_path;  ///< Non-empty: when finished, the model alone (float16) here.
  /// Object masks for the stage-2 heads (ParseObjectMaskSource's names); unused without them.
  std::string masks = "auto";
  double val_fraction = 0;       ///< SplitForTraining's.
  std::string split = "image";   ///< SplitForTraining's.
  int monitor_images = 64;       ///< SplitForTraining's.
  /// The launcher's environment (DistributedEnvFromProcess), as TrainDetector takes it; only
  /// rank 0 exports.
  DistributedEnv distributed;
};

/// What RunTraining reports before the training, and the training (TrainObserver).
class TrainRunObserver : public TrainObserver {
 public:
  virtual void OnFolderLoaded(const std::string& /*folder*/, std::size_t /*images*/) {}
  /// The object masks attached (only when the model has a stage-2 head).
  virtual void OnObjectMasks(const ObjectMaskCounts& /*counts*/) {}
  /// Right before the first iteration: the sets and the model trained (ParameterCount gives its
  /// size; it builds a second model, so an observer that prints it calls it).
  virtual void OnTrainingStart(const TrainMonitorSplit& /*sets*/, const ModelConfig& /*model*/) {}
  /// Right after the last iteration, before any export.
  virtual void OnTrainingEnd(const TrainResult& /*result*/) {}
};

struct TrainRunResult {
  TrainResult train;
  bool exported = false;         ///< export_path written (the run finished; rank 0).
  std::size_t train_images = 0;
  ObjectMaskCounts masks;        ///< All `without` when the model has no stage-2 head.
  std::string monitor_set;       ///< TrainMonitorSplit::monitor_name.
};

/// @throws what LoadCornellImages, SplitForTraining, TrainDetector and ExportModel throw.
TrainRunResult RunTraining(const TrainRunParams& params, TrainRunObserver* observer = nullptr);

/// `train --json`: TrainResultJson with "checkpoint", "exported" (path or null), "train_images",
/// "object_masks" {from_file, from_colour, from_depth, without} and "monitor_set".
nlohmann::json TrainRunJson(const TrainRunResult& result, const TrainRunParams& params);

/// `train`'s text: FormatTrainResult, then "model exported to PATH" when it was.
std::string FormatTrainRun(const TrainRunResult& result, const TrainRunParams& params);

}  // namespace graspkit::nets
