#pragma once
/// @file
/// A paired comparison of two k-fold runs (two CrossValidate work folders) tested on the same
/// images: per fold and pooled, at each reported Jaccard threshold — an ablation's verdict with
/// its uncertainty. No LibTorch here: it reads protocol.json and foldK.json (fold_file.h).

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "graspkit/core/paired_test.h"
#include "graspkit/nets/fold_file.h"

namespace graspkit::nets {

/// One threshold's comparison.
struct ThresholdComparison {
  std::vector<std::pair<int, PairedComparison>> per_fold;  ///< (fold index, its comparison), by fold.
  PairedComparison pooled;                                 ///< All compared folds' images together.
};

/// What CompareRuns found.
struct RunComparison {
  nlohmann::json protocol_a, protocol_b;             ///< The two protocol.json documents.
  std::vector<JsonDifference> protocol_differences;  ///< Where they differ (outside the pairing keys).
  int folds = 0;                                     ///< The protocol's fold count.
  std::vector<int> folds_compared;                   ///< The folds finished in both, ascending.
  /// By threshold label ("0.25", ...; kReportedJaccardThresholds), in label order.
  std::map<std::string, ThresholdComparison> thresholds;
};

/// Pairs the per-image scores of the folds finished in both `work_a` and `work_b` by
/// "folder/name" and compares them (ComparePaired). The runs must agree on the protocol's
/// "data", "split", "folds" and "test_ids"; the rest (architecture, training) may differ and is
/// listed in `protocol_differences`.
/// @throws DataError when a folder is not a work folder (ReadProtocol), the runs were not tested
///   on the same images (naming the first differing key), no fold is finished in both, a fold's
///   per-image scores are missing or malformed, an image is scored twice, or a fold's scored
///   images differ between the runs or are none.
RunComparison CompareRuns(const std::filesystem::path& work_a, const std::filesystem::path& work_b);

/// `compare --json`: {a, b, protocol_differences [{key, a, b}], folds, folds_compared, images,
/// thresholds {label: {images, accuracy_a, accuracy_b, difference, standard_error, both, only_a,
/// only_b, neither, p_value, per_fold [... + fold]}}}.
nlohmann::json RunComparisonJson(const RunComparison& r, const std::string& work_a, const std::string& work_b);

/// `compare`'s text: the protocols' differences, J > 0.25 by fold, then every threshold pooled
/// (accuracies, the difference and its paired SE in points, discordant images, McNemar's p).
std::string FormatRunComparison(const RunComparison& r, const std::string& work_a, const std::string& work_b);

}  // namespace graspkit::nets
