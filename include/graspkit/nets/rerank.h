#pragma once
/// @file
/// A learned re-ranking of the detector's top candidates (issue 16: the misses are in the
/// ranking — a correct grasp is among the top 3 for 98 % of held-out images, first for 88 %).
///
/// Each of the first `candidates` ranked grasps of a detection is described by a few numbers that
/// the detector's own score does not combine: its score and rank, its size against the other
/// candidates', how many other candidates agree with it (score-weighted overlap, the vote of a
/// cluster), and where the model has them what the object mask and the object box say about it
/// (on the object at the centre, free space at the finger tips, the object's extent along the
/// opening, the box's closing direction). A linear score of those numbers is fitted on the
/// training images with a listwise loss (the softmax over one image's candidates should put its
/// mass on the correct ones, ListNet), and the candidates are put in that order.
///
/// The fit is deterministic (full-batch gradient descent from zero weights). No LibTorch here.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "graspkit/nets/cross_validate.h"
#include "graspkit/nets/inference_detector.h"
#include "graspkit/nets/evaluate.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/labeled_image.h"
#include "graspkit/nets/test_time_augmentation.h"

namespace graspkit::nets {

/// The names of the features, in the order RerankFeatures gives them.
const std::vector<std::string>& RerankFeatureNames();

/// The features of the first min(candidates, detection.grasps.size()) ranked grasps, one row
/// each (RerankFeatureNames order); the object mask, when there is one, has the image's size.
/// @pre candidates ≥ 1.
std::vector<std::vector<double>> RerankFeatures(const DetectionOutput& detection, int candidates);

/// One training image: its candidates' features and which of them are correct (rectangle metric
/// at the fit's Jaccard threshold).
struct RerankExample {
  std::vector<std::vector<double>> features;
  std::vector<bool> correct;
};

/// How a reranker is fitted.
struct RerankFitParams {
  int candidates = 10;            ///< Candidates re-ranked per image. @pre in [2, 100].
  double jaccard = 0.25;          ///< A candidate is correct when its BestMatchingIoU is above this. @pre in (0, 1).
  double l2 = 1e-2;               ///< Weight decay on the (standardised) weights. @pre ≥ 0.
  int iterations = 3000;          ///< Gradient steps (Adam, full batch). @pre ≥ 1.
  double learning_rate = 0.05;    ///< @pre > 0.
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// A fitted reranker: standardisation and linear weights over RerankFeatureNames.
struct Reranker {
  int candidates = 10;
  std::vector<double> mean, scale, weights;
  /// What the fit saw: images, images with a correct candidate, top-1 among the candidates before
  /// and after re-ranking, on the training images.
  nlohmann::json fit;

  /// The linear score of one candidate's features.
  double Score(const std::vector<double>& features) const;
  /// The detection with its first `candidates` grasps put in the reranker's order. Scores keep the
  /// detector's scale: the k-th grasp after re-ranking gets the k-th highest of those grasps'
  /// scores, so every later rule (thresholds, selection by score) sees the new order. The stage-2
  /// outputs are kept.
  DetectionOutput Apply(DetectionOutput detection) const;

  nlohmann::json ToJson() const;
  /// @throws DataError naming `source` for a malformed reranker (another feature list, sizes that
  ///   do not match, non-finite numbers).
  static Reranker FromJson(const nlohmann::json& j, const std::string& source);
};

/// Runs `detector` on every image with ground truth and collects its candidates' features and
/// correctness. `progress(done, total)` after each image when set.
std::vector<RerankExample> CollectRerankExamples(GraspDetector& detector, const std::vector<LabeledImage>& images,
                                                 const RerankFitParams& params,
                                                 const std::function<void(int, int)>& progress = {});

/// Fits a reranker on `examples` (images without a correct candidate, or with only correct ones,
/// carry no ranking information and are left out of the loss but counted in `fit`).
/// @throws std::invalid_argument for bad params; DataError when no example carries information.
Reranker FitReranker(const std::vector<RerankExample>& examples, const RerankFitParams& params);

/// Writes / reads a reranker file (JSON, written through a temporary file and a rename).
/// @throws DataError naming the file when it cannot be written, or is missing or malformed.
void WriteReranker(const std::filesystem::path& file, const Reranker& reranker);
Reranker ReadReranker(const std::filesystem::path& file);

/// Where a cross-validation fold's reranker learns from.
enum class RerankFitSource {
  kTrain,       ///< The fold's model on the fold's training images.
  /// Each other finished fold's model on that fold's held-out images: out-of-fold candidates, as
  /// a new image gets them (those models did train on this fold's test images).
  kOtherFolds,
};

/// The reranker of one fold (what CrossValidationParams::fit_choose fits): candidates from
/// `source` (other folds' models run as `options` says: CreateInferenceDetector), FitReranker, and the result kept
/// as `fit.dir`/foldK.rerank.json. Its `fit` also records "fit_on" ("train" | "other-folds") and
/// "fit_images".
/// @throws DataError for kOtherFolds when no other fold is finished, or as FitReranker and
///   WriteReranker.
Reranker FitFoldReranker(const FoldFit& fit, const RerankFitParams& params, RerankFitSource source,
                         const InferenceOptions& options, const std::function<void(int, int)>& progress = {});

/// `choose` (empty: the top-1) applied to the re-ranked detection.
GraspChooser WithReranker(Reranker reranker, GraspChooser choose);

}  // namespace graspkit::nets
