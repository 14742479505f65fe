#pragma once
/// @file
/// Where a trained stage-1 detector loses the images it was trained on (issue 27, item 1): the
/// RPN's recall of the ground-truth boxes, the head's ranking before and after the grasp-level
/// NMS, and the box regression against its targets, per data folder, on the network canvas.
/// `graspkit-lab diagnose`. No LibTorch in this header.
///
/// Everything is measured the way training sees an image: letterboxed onto the canvas without
/// augmentation (AugmentToCanvas), each ground-truth grasp as its unrotated box (x ± w/2, y ± h/2:
/// GraspsToTargets), matched by axis-aligned IoU (the RPN's and head's matching). Correct means
/// the rectangle metric (IsCorrectGrasp: J > 0.25, angle within 30°), which is scale-free, so a
/// canvas score equals the image's.

#include <array>
#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "graspkit/nets/model_config.h"

namespace graspkit::nets {

/// An axis-aligned box on the canvas, px.
struct CanvasBox {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;
};

/// For each box of `truth`, its largest IoU with any box of `candidates` (box_ops' BoxIou, what the
/// training matches with); 0 when there are no candidates.
std::vector<double> BestIous(const std::vector<CanvasBox>& truth, const std::vector<CanvasBox>& candidates);

/// Ground-truth size classes by canvas opening w, px: [0, 16), [16, 32), [32, ∞); 16 and 32 are
/// the default anchor sizes of P2 and P3.
inline constexpr std::array<double, 2> kOpeningEdgesPx{16.0, 32.0};
inline constexpr int kOpeningBuckets = 3;
/// The bucket of an opening: 0, 1 or 2.
int OpeningBucket(double opening_px);
/// "<16", "16-32", ">=32".
std::string OpeningBucketLabel(int bucket);

/// Ground truths matched at IoU ≥ 0.5 and ≥ 0.7 (the head's and the RPN's positive thresholds).
struct RecallCounts {
  int truths = 0, at_05 = 0, at_07 = 0;
  double Recall05() const { return truths > 0 ? static_cast<double>(at_05) / truths : 0.0; }
  double Recall07() const { return truths > 0 ? static_cast<double>(at_07) / truths : 0.0; }
};

/// Recall over every ground truth and by opening bucket.
struct RecallTable {
  RecallCounts all;
  std::array<RecallCounts, kOpeningBuckets> by_opening{};
  /// Adds one image's ground truths: best_iou[i] (BestIous) and opening_px[i] of truth i.
  /// @throws std::invalid_argument when the two differ in length.
  void Add(const std::vector<double>& best_iou, const std::vector<double>& opening_px);
};

/// Percentiles of a sample (core/stats.h); all 0 for an empty one.
struct Spread {
  int count = 0;
  double min = 0, p05 = 0, p25 = 0, median = 0, p75 = 0, p95 = 0, max = 0;
};
Spread SpreadOf(const std::vector<double>& values);

/// The oracle best-of-K reported: is a correct grasp among the first K?
inline constexpr std::array<int, 3> kDiagnoseBestOfK{1, 3, 5};

/// The head's ranking, per image. Candidates are the (proposal, angle bin) pairs above the score
/// threshold before the per-class NMS; detections are what the NMS keeps, ranked (top-1 first).
/// The NMS never removes the best-scoring candidate, so the top-1 is the candidates' top-1; what
/// the NMS decides is what comes after it.
struct RankingCounts {
  int images = 0;
  int any_candidate_correct = 0;  ///< Some candidate is correct.
  int top1_correct = 0;
  std::array<int, kDiagnoseBestOfK.size()>
      best_of_detections{};  ///< A correct one in the top K after the NMS.
  std::array<int, kDiagnoseBestOfK.size()> best_of_candidates{};  ///< ... in the top K candidates by score.
  // The images whose top-1 is wrong, by the fate of their best-scoring correct candidate:
  int wrong_without_correct = 0;      ///< No candidate is correct.
  int wrong_kept_below = 0;           ///< It is a detection, ranked below the top-1.
  int wrong_suppressed_by_top1 = 0;   ///< The NMS removed it for the (wrong) top-1 of its angle bin.
  int wrong_suppressed_by_other = 0;  ///< ... for another wrong detection of its bin.
  int wrong_cut = 0;                  ///< Not suppressed, but beyond detections_per_image.
  Spread first_correct_rank;          ///< 1-based rank of the first correct detection, where there is one.
};

/// The box regression, canvas px; ratios are predicted / labelled.
struct RegressionStats {
  // Each ground truth against the proposal that overlaps it most (the RPN's regression).
  Spread best_proposal_w_ratio, best_proposal_h_ratio;
  // The proposals positive for the head (IoU ≥ head_fg_iou with a ground truth, the best one as
  // training matches), before and after the head's regression.
  int positives = 0;
  Spread proposal_w_ratio, proposal_h_ratio, decoded_w_ratio, decoded_h_ratio;
  Spread proposal_iou, decoded_iou;
  /// The targets training would give them (EncodeBoxes(proposal, truth), kHeadBoxWeights units
  /// 10, 10, 5, 5) and the head's deltas, per component dx, dy, dw, dh.
  std::array<Spread, 4> target_deltas, predicted_deltas;
  /// DecodeBoxes clamps dw, dh above this (weighted units: 5 · log(1000/16)); the training does
  /// not clamp the targets, so those above it could not be reached.
  double delta_clamp = 0;
  int targets_beyond_clamp = 0;
  // Each image's top-1 detection against the ground truth whose box it overlaps most.
  int top1_matched = 0;
  Spread top1_w_px, top1_h_px, truth_w_px, truth_h_px, top1_w_ratio, top1_h_ratio;
};

/// One data folder's diagnosis.
struct FolderDiagnosis {
  std::string folder;  ///< As given.
  int images = 0;      ///< Images with at least one ground truth on the canvas.
  int truths = 0;
  Spread truth_opening_px, truth_jaw_px;  ///< The ground truths' w and h on the canvas.
  double rpn_candidates_per_image = 0, proposals_per_image = 0, candidates_per_image = 0;
  /// Best anchor IoU per ground truth: the RPN trains on anchors at IoU ≥ rpn_fg_iou (0.7) and on
  /// each truth's best anchors ("low-quality" matches) below that.
  RecallTable anchors;
  /// The same for other anchor sizes (DiagnoseOptions::anchor_sizes), geometry only.
  std::vector<RecallTable> alternative_anchors;
  RecallTable rpn_candidates;  ///< Before the RPN's NMS (rpn_pre_nms_test per level).
  RecallTable proposals;       ///< After it: the rpn_post_nms_test proposals the head sees.
  RankingCounts ranking;
  RegressionStats regression;
};

struct DiagnoseOptions {
  std::string device = "cpu";  ///< "cpu", "cuda" or "cuda:N".
  int threads = 1;             ///< Intra-op threads. @pre ≥ 1.
  int max_images = 0;          ///< Per folder, the first this many images (0: all). @pre ≥ 0.
  /// Proposals the head sees (ModelConfig::rpn_post_nms_test; an inference parameter, no
  /// retraining): 0 keeps the checkpoint's. @pre ≥ 0.
  int proposals = 0;
  /// Other anchor sizes (4 per set, P2..P5) whose coverage of the ground truths is reported.
  std::vector<std::vector<double>> anchor_sizes;
};

struct Diagnosis {
  std::filesystem::path model;
  ModelConfig config;
  std::vector<std::vector<double>> anchor_sizes;  ///< DiagnoseOptions::anchor_sizes.
  std::vector<FolderDiagnosis> folders;           ///< In the order given.
};

/// Called after each image: folder, images done, images in the folder.
using DiagnoseProgress = std::function<void(const std::string& folder, int done, int total)>;

/// Runs the checkpoint over each Cornell folder (LoadCornellImages, one folder at a time).
/// @throws DataError for a bad checkpoint or folder; std::invalid_argument for bad options (an
///   anchor set that is not 4 positive sizes, threads < 1).
Diagnosis DiagnoseDetector(const std::filesystem::path& checkpoint, const std::vector<std::string>& folders,
                           const DiagnoseOptions& options = {}, const DiagnoseProgress& progress = {});

nlohmann::json DiagnosisJson(const Diagnosis& d);
/// The tables of a diagnosis as text (recall, ranking, regression, one column per folder).
std::string FormatDiagnosis(const Diagnosis& d);

}  // namespace graspkit::nets
