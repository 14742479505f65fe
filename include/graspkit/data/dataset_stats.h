#pragma once
/// @file
/// What `graspkit dataset stats` reports about a Cornell folder (images, rectangles, the spread of
/// the positive rectangles' sizes and angles), and `graspkit score`'s scoring against it.

#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "graspkit/core/rectangle_metric.h"
#include "graspkit/core/stats.h"
#include "graspkit/data/cornell.h"

namespace graspkit {

/// Counts and statistics of a set of Cornell samples (ComputeCornellStats).
struct CornellStats {
  long images = 0;       ///< Samples.
  long with_depth = 0;   ///< Samples with a depth image.
  long positive = 0;     ///< Positive rectangles, NaN ones not counted.
  long negative = 0;     ///< Negative rectangles, NaN ones not counted.
  long skipped_nan = 0;  ///< Rectangles (positive or negative) dropped for a NaN or infinite corner.
  /// Positive rectangles per sample, one value a sample.
  SampleSummary positives_per_image;
  /// Over every positive rectangle: opening w and jaw size h in pixels, angle theta in degrees.
  /// All 0 (count 0) when there is no positive rectangle.
  SampleSummary w_px, h_px, theta_deg;
};

/// Loads the labels of every sample (LoadLabels) and counts them.
/// @throws DataError when a label file cannot be read or parsed.
CornellStats ComputeCornellStats(const std::vector<CornellSample>& samples);

/// The report `graspkit dataset stats` prints: counts, then min / mean / max of the positives per
/// image, w, h (pixels) and θ (degrees), one line each.
std::string FormatCornellStats(const CornellStats& stats);
/// The same as `dataset stats --json` prints it: the counts, and {"min", "mean", "max"} (nulls
/// when empty) for per_image, w_px, h_px and theta_deg.
nlohmann::json CornellStatsToJson(const CornellStats& stats);

/// Every sample's positive labels as its ranked predictions (`graspkit dataset to-pred`: a file
/// that `score` rates 1.0, or, moved by `dx_px`, `dy_px`, a known miss).
/// @throws DataError when a label file cannot be read or parsed.
std::map<std::string, std::vector<Grasp>> LabelsAsPredictions(const std::vector<CornellSample>& samples,
                                                              double dx_px = 0.0, double dy_px = 0.0);

/// Top-1 scoring of predictions (sample name → ranked grasps) against the samples' labels with
/// the rectangle metric (ScoreTop1): every sample is scored, and one without a prediction (or
/// with an empty list) counts as wrong, so leaving out the hard images cannot raise the score.
/// `samples` may pool several folders (ScanCornellFolders).
/// @throws DataError naming `what` when a prediction names a sample that is not among `samples`,
///   when two samples share a name (naming both images), or a label file cannot be read.
RectangleMetricAccumulator ScorePredictions(const std::map<std::string, std::vector<Grasp>>& predictions,
                                            const std::vector<CornellSample>& samples, const std::string& what);

/// `graspkit score --json`: {"images", "accuracy" (AccuracyTable), "unpredicted", "skipped_no_ground_truth"}.
nlohmann::json ScoreReportJson(const RectangleMetricAccumulator& acc);
/// `graspkit score`'s text: the counts, then a line per Jaccard threshold with its top-1 accuracy.
std::string FormatScoreReport(const RectangleMetricAccumulator& acc);

/// The number of grasps over every image of `predictions` (`dataset to-pred`'s count).
std::size_t CountGrasps(const std::map<std::string, std::vector<Grasp>>& predictions);

}  // namespace graspkit
