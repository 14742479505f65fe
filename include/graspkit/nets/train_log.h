#pragma once
/// @file
/// What a training run's history looks like on disk: the per-epoch CSV log and the loss/accuracy
/// plot. Both are pure functions of the history; the caller writes them. No LibTorch here.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "graspkit/nets/train.h"

namespace graspkit::nets {

/// The CSV log, one row per epoch after a header: epoch, step, lr, the five loss means, wall_s,
/// `monitor_set` (the monitor images' name: "val" or "train"), monitor_images, and the monitor
/// accuracy at J = 0.25/0.30/0.35/0.40 (empty where not measured).
std::string TrainLogCsv(const std::vector<EpochRecord>& history, const std::string& monitor_set);

/// A 900×380 8-bit BGR plot in two panels: the epoch-mean losses on a log scale (total in black,
/// head class in red, RPN in blue) and the monitor accuracy at J > 0.25 (green, 0 to 1), titled
/// with `monitor_set`. Non-finite or negative values are left out; an empty history gives the
/// empty panels.
cv::Mat TrainPlot(const std::vector<EpochRecord>& history, const std::string& monitor_set);

/// One progress line of an iteration: epoch, a 24-character bar, running losses, learning rate,
/// seconds per iteration, elapsed time and ETA (no line ending).
std::string FormatIterationLine(const IterationReport& report);

/// The line at the end of an epoch: loss, learning rate, wall time and, when measured, the
/// monitor set's accuracy at J > 0.25 (no line ending).
/// `train --json`'s run part: finished, epochs_completed, steps, wall_s and last_epoch {epoch,
/// loss, monitor_images, monitor_accuracy} ({} before the first epoch).
nlohmann::json TrainResultJson(const TrainResult& result);

/// `train`'s closing line: finished or stopped, epochs, iterations, wall time, the checkpoint.
std::string FormatTrainResult(const TrainResult& result, const std::string& checkpoint);

std::string FormatEpochLine(const EpochRecord& record, const std::string& monitor_set);

}  // namespace graspkit::nets
