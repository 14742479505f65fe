#pragma once
/// @file
/// The files of a k-fold work folder (nets::CrossValidate writes them, nets::CompareRuns reads
/// them): `protocol.json` (what the folds' results depend on), `foldK.json` (a finished fold's
/// scores, `per_image` among them) and `foldK.pt` (its checkpoint); and the per-image CSV.
/// This header is the one owner of their format. No LibTorch here.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "graspkit/core/grasp.h"
#include "graspkit/core/miss_class.h"
#include "graspkit/core/top_k.h"

namespace graspkit::nets {

/// One test image's score in a fold's `per_image` list: the best IoU of its top-1 grasp with a
/// ground-truth rectangle within 30° (0 without a prediction), so it is correct at J when iou > J.
/// The miss detail (nets::ImageScore's) is optional: fold files written before it was kept lack it.
struct ScoredImage {
  std::string folder;  ///< LabeledImage::group.
  std::string name;    ///< LabeledImage::name ("pcd0100").
  int id = -1;         ///< LabeledImage::id.
  double iou = 0;      ///< In [0, 1].
  std::optional<MissClass> miss;  ///< "miss": ClassifyMiss at J > 0.25 ("hit" when correct).
  std::optional<Grasp> top1;      ///< "top1": the scored grasp; absent without one (or without detail).
  std::optional<Grasp> ground_truth;  ///< "gt": the rectangle `miss` refers to.
  /// "top_k_iou": {"1", "3", "5"}: the best IoU among the top k distinct candidates.
  std::optional<std::array<double, kReportedTopK.size()>> top_k_iou;
};

/// Where two JSON documents differ: a leaf key (a JSON pointer without its leading '/') whose
/// value differs or exists in one document only.
struct JsonDifference {
  std::string key;
  nlohmann::json a, b;  ///< null where absent.
  bool in_a = true, in_b = true;
  /// `a.dump()`, or "absent".
  std::string AText() const { return in_a ? a.dump() : "absent"; }
  /// `b.dump()`, or "absent".
  std::string BText() const { return in_b ? b.dump() : "absent"; }
};

/// Every leaf where `a` and `b` differ, in key order; empty when they are equal.
std::vector<JsonDifference> JsonDifferences(const nlohmann::json& a, const nlohmann::json& b);

/// `work`/protocol.json.
std::filesystem::path ProtocolPath(const std::filesystem::path& work);
/// `work`/fold<fold>.json: a finished fold's result.
std::filesystem::path FoldResultPath(const std::filesystem::path& work, int fold);
/// `work`/fold<fold>.pt: the fold's checkpoint (the resume point while it trains).
std::filesystem::path FoldCheckpointPath(const std::filesystem::path& work, int fold);
/// Whether a fold's result file (FoldResultPath) is there: false when absent, true when it is a
/// regular file (or a link to one).
/// @throws DataError naming `file` when it is something else (a folder, a socket) or cannot be
///   inspected: a fold that cannot be read is not silently left out.
bool FoldResultExists(const std::filesystem::path& file);

/// The `per_image` list: [{"folder", "name", "id", "iou"}, ...] in the order given, each with the
/// keys of its optional fields that are set: "miss" (a class name), "top1" and "gt" ({"x", "y",
/// "w", "h", "theta_deg"}: pixels, degrees) and "top_k_iou" ({"1", "3", "5"}).
nlohmann::json PerImageJson(const std::vector<ScoredImage>& scores);

/// Reads a `per_image` list; the optional keys may be absent (older files).
/// @throws DataError naming `where` when `list` is not a list, or an entry lacks folder, name,
///   an integer id or a finite iou, has an unknown miss class, or a malformed optional key.
std::vector<ScoredImage> ReadPerImage(const nlohmann::json& list, const std::string& where);

/// CSV, one row per image: fold (-1 for none), folder, name, id, iou (exact, %.17g) and 0/1
/// correct at each reported Jaccard threshold; fields quoted when they hold , " or line breaks.
std::string PerImageCsv(const std::vector<std::pair<int, std::vector<ScoredImage>>>& folds);

/// CSV of the miss detail, one row per image: fold (-1 for none), folder, name, id, iou, miss,
/// top1_x, top1_y, top1_w, top1_h, top1_theta_deg, gt_x, ..., gt_theta_deg, top1_iou, top3_iou,
/// top5_iou; a field is empty where the image lacks it.
std::string MissCsv(const std::vector<std::pair<int, std::vector<ScoredImage>>>& folds);

/// A finished fold's result file, checked for what a summary reads from it: an integer `images`,
/// an `accuracy` object of numbers, and numbers `model_ms_per_image`, `ms_per_image`,
/// `train_wall_s`. `fold` (an integer), `per_folder` (an object), `per_image` (a list), the
/// stage-2 keys `variant` (a string: which grasp was scored, absent = the top-1),
/// `angle_error_deg`, `mask_iou` and `object_boxes` (objects), and `top_k` ({"1": {"0.25": accuracy, ...}, "3": ...,
/// "5": ...}) may be there too and are kept as they are; no other key may.
/// @throws DataError naming `file` when it is unreadable, not JSON, lacks those keys, has a key
///   of the wrong type (naming the key) or an unknown key.
nlohmann::json ReadFoldResult(const std::filesystem::path& file);

/// `fold_result` (a fold result, as ReadFoldResult reads it) without the ground truth: the "gt"
/// key (ScoredImage::ground_truth) removed from each entry of its `per_image` list, nothing else
/// changed; a result without the list comes back as it is, and so does an entry that is not an
/// object (ReadPerImage refuses it). The rectangles are the data set's labels (Cornell's must not
/// be redistributed); the rest (scores, miss classes, top-1 grasps) is the run's own.
nlohmann::json WithoutGroundTruth(nlohmann::json fold_result);

/// `folds-export`: copies the protocol.json and the finished fold files of `work` into `out` (new
/// or empty; created) without the ground truth (WithoutGroundTruth); checkpoints are not copied.
/// Everything is read and checked before anything is written. Returns how many fold files it wrote.
/// @throws DataError when `work` is not a work folder or has no finished fold, `out` is `work`
///   itself or a folder that is not empty, or a fold file is malformed.
int ExportFoldsWithoutGroundTruth(const std::filesystem::path& work, const std::filesystem::path& out);

/// Writes a fold result (2-space indented JSON and a newline) atomically.
/// @throws DataError naming `file` when it cannot be written.
void WriteFoldResult(const std::filesystem::path& file, const nlohmann::json& result);

/// A finished fold's per-image scores, for a comparison; needs only the `per_image` key, but
/// every key there is checked as ReadFoldResult checks it.
/// @throws DataError naming `file` when it is unreadable, has no `per_image` (written before
///   they were kept), the list is malformed, or a key is unknown or of the wrong type.
std::vector<ScoredImage> ReadFoldScores(const std::filesystem::path& file);

/// The protocol of an existing work folder, for reading its folds back.
/// @throws DataError when `work` is not a folder, has no protocol.json, or the protocol has no
///   positive integer "folds".
nlohmann::json ReadProtocol(const std::filesystem::path& work);

/// Binds `work` to `protocol`: writes protocol.json when there is none (and no fold file either),
/// returns when the stored one equals `protocol`.
/// @throws DataError when `work` holds fold files but no protocol.json (they cannot be checked),
///   or a protocol that differs (naming the first differing key and both values); nothing is
///   written then.
void CheckFoldProtocol(const std::filesystem::path& work, const nlohmann::json& protocol);

}  // namespace graspkit::nets
