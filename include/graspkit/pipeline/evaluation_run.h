#pragma once
/// @file
/// `graspkit eval` as one call: a model scored on Cornell folders (nets::Evaluate), or k-fold
/// cross-validation (nets::CrossValidate), with the scored grasp chosen by a pipeline variant,
/// the stage-2 heads' object masks attached, and the per-image CSV and the misses written.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/cross_validate.h"
#include "graspkit/nets/distributed.h"
#include "graspkit/nets/inference_detector.h"

namespace graspkit {

/// What RunEvaluation scores and writes. Output paths are checked by the caller (they are the
/// command line's to name); empty ones are not written.
struct EvaluationRunParams {
  std::vector<std::string> data;  ///< Cornell folders, full frames or flat crops. @pre not empty.
  /// One model's checkpoint (nets::ResolveModelPath: empty = $GRASPKIT_MODEL or the shipped one).
  /// Unused with `folds`.
  std::string model;
  nets::InferenceOptions inference;  ///< Device, threads, test-time augmentation and zoom.
  std::string variant = "fused";     ///< The scored grasp (ParseGraspVariant's names).
  /// With `folds`: false scores each image's top-1 and records no variant.
  bool variant_given = true;
  int folds = 0;                     ///< k > 0: k-fold cross-validation instead of one model.
  std::string split = "image";       ///< With `folds`: "image" or "object" (ParseSplitKind).
  /// With `folds`: the work folder (empty: folds-SPLIT-K); rerun to resume.
  std::filesystem::path work;
  nets::ModelConfig model_config;    ///< With `folds`: the architecture every fold trains.
  nets::TrainConfig train;           ///< With `folds`: every fold's training.
  bool rescore = false;              ///< With `folds`: CrossValidationParams::rescore.
  std::filesystem::path score_into;  ///< With `folds`: CrossValidationParams::score_into.
  std::vector<std::string> train_extra;  ///< With `folds`: CrossValidationParams::train_extra's folders.
  /// With `folds`: CrossValidationParams::distributed (a launcher's ranks train each fold
  /// data-parallel). A rank other than 0 returns an empty summary and writes no output.
  nets::DistributedEnv distributed;
  std::filesystem::path per_image_csv;   ///< Each image's score (nets::PerImageCsv).
  std::filesystem::path misses_dir;      ///< misses.csv and misses.png (nets::WriteMissFiles).
  int misses_count = 24;                 ///< Misses on the contact sheet.

  /// The combinations a command line can get wrong, checked before any data loads: `rescore`
  /// needs `folds`; `score_into` needs a lever to score with (a given variant, test-time
  /// augmentation or zoom). The messages name `graspkit-lab eval`'s flags.
  /// @throws std::invalid_argument "--rescore needs --folds" or "--score-into needs --variant,
  ///   --tta, --zoom or --accurate".
  void Validate() const;
};

/// What RunEvaluation reports while it runs; the folds' training through CrossValidationObserver.
class EvaluationRunObserver : public nets::CrossValidationObserver {
 public:
  /// After each data folder is read.
  virtual void OnFolderLoaded(const std::string& /*folder*/, std::size_t /*images*/) {}
  /// After the object masks of the stage-2 heads are attached to `data` or to `train_extra`.
  virtual void OnObjectMasks(bool /*train_extra*/, const nets::ObjectMaskCounts& /*counts*/) {}
  /// One model: its description, before scoring.
  virtual void OnModel(const std::string& /*description*/) {}
  /// One model: after each image is scored.
  virtual void OnImageScored(int /*done*/, int /*total*/) {}
};

struct EvaluationRunResult {
  /// nets::EvaluationSummaryJson (with "variant", "inference", and "mask_iou" and "object_boxes"
  /// when the model has those heads) or nets::CrossValidationSummaryJson; "misses" (the classes
  /// WriteMissFiles wrote) when misses_dir is set and the summary has none.
  nlohmann::json summary;
  int folds_completed = 0;  ///< With `folds`: fewer than `folds` when time ran out.
};

/// Loads the images, scores the model or runs the folds, and writes the outputs asked for.
/// @throws std::invalid_argument for a bad variant, split or fold parameter; DataError for data,
///   checkpoints or work folders that do not fit (as nets::Evaluate and nets::CrossValidate).
EvaluationRunResult RunEvaluation(const EvaluationRunParams& params, EvaluationRunObserver* observer = nullptr);

}  // namespace graspkit
