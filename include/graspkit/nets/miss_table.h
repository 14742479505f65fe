#pragma once
/// @file
/// Miss classes (core/miss_class.h) pooled image by image over the finished folds of k-fold work
/// folders (fold_file.h), overall and per data folder: `graspkit misses`; and the worst misses,
/// for `graspkit eval --misses`'s contact sheet. No LibTorch here.

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "graspkit/core/miss_class.h"
#include <opencv2/core.hpp>

#include "graspkit/nets/fold_file.h"
#include "graspkit/nets/labeled_image.h"

namespace graspkit::nets {

/// Images per miss class; every class of kMissClasses is a key (0 when none).
using MissCounts = std::map<MissClass, int>;

/// {"no_grasp": n, "hit": n, ...}: every class of kMissClasses, ToString's names.
nlohmann::json MissCountsToJson(const MissCounts& counts);

struct MissTable {
  int images = 0;                                 ///< Images pooled.
  MissCounts all;                                 ///< Over every image.
  std::map<std::string, MissCounts> per_folder;   ///< By ScoredImage::folder ("cornell", "cornell-crops").
  std::map<std::string, int> folder_images;       ///< Images per folder.
  std::vector<std::filesystem::path> fold_files;  ///< The fold results read, in order.
};

/// Tabulates `images`, each counted once.
/// @throws DataError naming `where` and the image when one has no miss class.
MissTable TabulateMisses(const std::vector<ScoredImage>& images, const std::string& where);

/// A miss that WorstMisses picked: its image (pointing into WorstMisses' argument) and the fold
/// it was scored in.
struct RankedMiss {
  int fold = -1;                       ///< The fold, or -1 for none (eval without --folds).
  const ScoredImage* image = nullptr;  ///< Never null; its miss class is set and not kHit.
};

/// The `count` worst misses at J > 0.25 among `folds` (each image with the fold it was scored in,
/// -1 for none: CrossValidationResult::per_image): the images whose miss class is not kHit and
/// that have a ground-truth rectangle (ScoredImage::ground_truth, what a contact sheet draws a
/// miss against), those not found among the top 5 (ScoredImage::top_k_iou's last, 0 without it,
/// not correct at J > 0.25) first, then by ascending IoU; ties keep the order of `folds`. Fewer
/// when there are fewer such misses. The result points into `folds`: keep it alive.
/// @pre count >= 0 (std::invalid_argument otherwise).
/// @throws DataError naming `where` (the option), the image and its fold when any image of
///   `folds` has no miss class (its fold file was scored before they were kept).
std::vector<RankedMiss> WorstMisses(const std::vector<std::pair<int, std::vector<ScoredImage>>>& folds,
                                    int count, const std::string& where);

/// The contact sheet of WorstMisses(folds, count, where): each miss's image (found in `images` by
/// folder and name; one not there is left out) with its ground truth and top-1 drawn, captioned
/// with name, folder, fold, miss class, IoU, top-5 IoU and angle error. Empty when no miss is drawn.
/// @throws as WorstMisses, and DataError when an image's pixels cannot be read.
cv::Mat MissContactSheet(const std::vector<std::pair<int, std::vector<ScoredImage>>>& folds,
                         const std::vector<LabeledImage>& images, int count, const std::string& where);

/// Pools the per-image miss classes of every finished fold (foldK.json) of each work folder; an
/// image scored in two of the folders (two variants of one run) counts twice.
/// @throws DataError when a folder is not a work folder (ReadProtocol), has no finished fold, or a
///   fold's per-image list lacks the miss classes (written before they were kept: rescore it).
MissTable PoolMissClasses(const std::vector<std::filesystem::path>& works);

/// `eval --misses DIR`: writes DIR/misses.csv (MissCsv: every image's class) and DIR/misses.png
/// (MissContactSheet of the worst `count`; none when nothing was missed), and returns the images
/// per class (MissCountsToJson). @throws DataError as MissContactSheet and TabulateMisses, or when
/// a file cannot be written.
nlohmann::json WriteMissFiles(const std::filesystem::path& dir,
                              const std::vector<std::pair<int, std::vector<ScoredImage>>>& folds,
                              const std::vector<LabeledImage>& images, int count);

/// `misses --json`: {images, classes, per_folder {folder: {images, classes}}, fold_files}.
nlohmann::json MissTableJson(const MissTable& t);
/// `misses`' text: one row per class, the count and share of all images and of each folder's.
std::string FormatMissTable(const MissTable& t);

}  // namespace graspkit::nets
