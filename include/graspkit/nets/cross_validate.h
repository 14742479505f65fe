#pragma once
/// @file
/// k-fold cross-validation of the grasp detector (`graspkit eval --folds`): train on k − 1
/// folds, score the held-out one, pool. A work folder keeps each finished fold (fold_file.h), so
/// a rerun resumes where the last stopped; protocol.json binds the folder to one protocol. No
/// LibTorch here.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "graspkit/data/splits.h"
#include "graspkit/nets/evaluate.h"
#include "graspkit/nets/fold_file.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/labeled_image.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train_config.h"
#include "graspkit/nets/test_time_augmentation.h"
#include "graspkit/nets/distributed.h"
#include "graspkit/nets/train.h"
#include "graspkit/nets/inference_detector.h"

namespace graspkit::nets {

/// What a cross-validation run does.
struct CrossValidationParams {
  ModelConfig model;  ///< The architecture every fold trains. @pre Validate() passes.
  /// Every fold's training. `max_minutes` (> 0) bounds this whole call, across folds: a fold cut
  /// short keeps its checkpoint and the next call resumes it. @pre Validate() passes.
  TrainConfig train;
  int folds = 5;                             ///< k. @pre 2 ≤ k ≤ 20.
  SplitKind split = SplitKind::kImageWise;   ///< Folds by seeded image ids, or object blocks.
  std::filesystem::path work;                ///< The work folder (created). @pre not empty.
  DetectorOptions eval;                      ///< Device and threads for scoring the folds.
  /// Test-time augmentation when scoring the folds; with anything but
  /// kNone `rescore` cannot reproduce the stored scores, so use score_into.
  TtaMode tta = TtaMode::kNone;
  /// The zoomed second pass when scoring the folds (zoom.h); as `tta`, only for scoring, not for
  /// rescore.
  ZoomParams zoom;
  /// Score the finished folds' checkpoints again and add their per-image scores to foldK.json
  /// (the accuracy must come out the same); trains nothing. The work folder must exist.
  bool rescore = false;
  /// Return each fold's per-image scores (CrossValidationResult::per_image). Without `rescore`,
  /// a finished fold lacking them is refused before any training.
  bool collect_per_image = false;
  /// Which grasp of each detection is scored (Evaluate's `choose`): empty = the top-1. Used when
  /// scoring trained folds and by `score_into`.
  GraspChooser choose;
  /// The chooser's name ("fused", "refined", ...; empty: the top-1). The fold results and
  /// score_into's protocol record it with the levers of inference() added (scored_variant()).
  std::string variant;
  /// Non-empty: score the finished folds' checkpoints of `work` with `choose` and write the
  /// results as a work folder of their own here (protocol.json = work's plus "variant"), so that
  /// `graspkit compare WORK SCORE_INTO` pairs the variants image by image. Trains nothing. Folds
  /// already scored there are kept, so a rerun scores only the folds finished since.
  std::filesystem::path score_into;
  /// Images added to every fold's training set and never tested (synthetic scenes, say): the
  /// folds, and so the held-out images, are cut from `images` alone. Their count per folder is part
  /// of the protocol (protocol.json's "train_extra", absent when there are none).
  std::vector<LabeledImage> train_extra;
  /// The launcher's environment (DistributedEnvFromProcess): with world_size > 1 every fold trains
  /// data-parallel (TrainDetector), every rank scores the fold the same way, and only rank 0 writes
  /// the work folder (protocol.json, foldK.json; its checkpoints, as TrainDetector does). Every rank
  /// must see the work folder (a shared file system).
  DistributedEnv distributed;
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
  /// How the folds' checkpoints are run: `eval`, `tta` and `zoom` (CreateInferenceDetector).
  InferenceOptions inference() const { return {eval, tta, zoom}; }
  /// The name the scored folds record: ScoredVariantName(`variant`, inference()).
  std::string scored_variant() const { return ScoredVariantName(variant, inference()); }
};

/// Progress; every method has an empty default. Folds are 0-based.
class CrossValidationObserver {
 public:
  virtual ~CrossValidationObserver() = default;
  /// Before fold `fold` of `folds` trains (also when it resumes a checkpoint).
  virtual void OnFoldTraining(int /*fold*/, int /*folds*/, std::size_t /*train_images*/, std::size_t /*test_images*/) {}
  /// The observer of that fold's training; nullptr: none.
  virtual TrainObserver* FoldTrainObserver(int /*fold*/) { return nullptr; }
  /// Before a finished fold's checkpoint is scored again (rescore).
  virtual void OnFoldRescoring(int /*fold*/, int /*folds*/, const std::filesystem::path& /*checkpoint*/) {}
};

/// The pooled result. Accuracies and times are image-weighted means over the finished folds.
struct CrossValidationResult {
  int folds = 0;             ///< k.
  int folds_completed = 0;   ///< Finished folds (those in `per_fold`); < k when time ran out.
  int images = 0;            ///< Test images over the finished folds.
  std::map<std::string, double> accuracy;  ///< Threshold label ("0.25") → pooled top-1 accuracy.
  double model_ms_per_image = 0;           ///< Network time per image (ms).
  double ms_per_image = 0;                 ///< End-to-end time per image (ms).
  double train_wall_s = 0;                 ///< Summed training wall time of the finished folds (s).
  /// Each finished fold's foldK.json, less `per_image`, in fold order.
  std::vector<nlohmann::json> per_fold;
  /// Pooled top-k accuracy, k ("1", "3", "5") → threshold label → accuracy, when every finished
  /// fold's result has `top_k` (empty otherwise).
  std::map<std::string, std::map<std::string, double>> top_k;
  /// (fold, its per-image scores) for each finished fold, with collect_per_image only.
  std::vector<std::pair<int, std::vector<ScoredImage>>> per_image;
};

/// {folder: {"images", "accuracy"}} of an evaluation: the `per_folder` of foldK.json and of
/// `graspkit eval`'s output.
nlohmann::json PerFolderJson(const EvaluationResult& result);

/// `graspkit eval --json` of one model: images, split "none", folds 0, accuracy, model_ms_per_image,
/// ms_per_image, model (`model`), per_folder, skipped_no_ground_truth, angle_error_deg {mean, p95,
/// images} (EvaluationResult::angle_error), top_k (TopKJson) and misses (MissCountsJson).
nlohmann::json EvaluationSummaryJson(const EvaluationResult& result, const std::filesystem::path& model);

/// `graspkit eval --folds --json`: images, split (`split`), folds, folds_completed, accuracy,
/// model_ms_per_image, ms_per_image, train_wall_s, work (`work`), per_fold, and top_k when the
/// folds have it (CrossValidationResult::top_k).
nlohmann::json CrossValidationSummaryJson(const CrossValidationResult& result, const std::string& split,
                                          const std::filesystem::path& work);

/// `graspkit eval`'s text from either summary above: images, split and folds, the accuracy table,
/// top-k, the miss classes at J > 0.25, the stage-2 parts present, and the time per image;
/// `variant` names the scored grasp in the angle-error line.
std::string FormatEvaluationSummary(const nlohmann::json& summary, const std::string& variant);

/// The evaluation's per-image scores as a fold file keeps them (ScoredImage::folder = group).
std::vector<ScoredImage> ToScoredImages(const EvaluationResult& result);

/// What the results of a fold run depend on: the images per folder name (paths differ between
/// machines), the architecture, the training less what only changes speed or bookkeeping
/// (max_minutes, threads, device, checkpoint_every_iters, monitor_every_epochs), the split and
/// each fold's test ids, and the images per folder of `train_extra` when there are any (key
/// "train_extra"; CrossValidationParams::train_extra). Stored as the work folder's protocol.json.
nlohmann::json FoldProtocol(const std::vector<LabeledImage>& images, const ModelConfig& model,
                            const TrainConfig& train, SplitKind split, const std::vector<Fold>& folds,
                            const std::vector<LabeledImage>& train_extra = {});

/// Runs (or resumes, or rescores) the cross-validation of `images` in params.work.
/// Finished folds (foldK.json) are read back, not retrained; the others are trained from their
/// checkpoint (foldK.pt) and scored (Evaluate), and their result written, one by one, until
/// max_minutes is spent.
/// @throws std::invalid_argument for bad params or a split the images cannot make;
///   DataError when the work folder holds another protocol or folds without one, a fold file is
///   malformed, per-image scores needed are missing, or for rescore: no protocol.json, a missing
///   checkpoint, scores that do not reproduce the stored ones, or no finished fold.
CrossValidationResult CrossValidate(const CrossValidationParams& params, const std::vector<LabeledImage>& images,
                                    CrossValidationObserver* observer = nullptr);

/// The stage-2 parts of a fold result: "angle_error_deg": {"mean", "p95", "images"} and
/// "mask_iou": {"mean", "images"}, and "object_boxes": {"images", "objects", "found", "predicted",
/// "right", "recall", "precision", "mean_best_iou", "median_angle_error_deg"} (ObjectBoxSummary).
nlohmann::json AngleErrorJson(const EvaluationResult& result);
nlohmann::json MaskIouJson(const EvaluationResult& result);
nlohmann::json ObjectBoxJson(const EvaluationResult& result);

/// Top-k accuracy: {"1": {"0.25": accuracy, "0.30": ...}, "3": {...}, "5": {...}}
/// (EvaluationResult::top_k); a fold result's and `graspkit eval --json`'s "top_k".
nlohmann::json TopKJson(const EvaluationResult& result);

/// Images per miss class, every class present: {"hit": n, "no_grasp": n, ...} (ImageScore::miss).
nlohmann::json MissCountsJson(const EvaluationResult& result);

}  // namespace graspkit::nets
