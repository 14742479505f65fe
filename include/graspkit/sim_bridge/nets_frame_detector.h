#pragma once
/// @file
/// The grasp detector the simulation runs (`sim trials --detector`): graspkit::nets' detector
/// behind sim::FrameDetector, the seam of graspkit/sim/grasp_source.h. Its own small target
/// (graspkit::sim_bridge), so that the sim layer links no network and the nets layer no
/// simulator.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/nets/grasp_detector.h"
#include "graspkit/sim/grasp_source.h"

namespace graspkit::sim {

/// A loaded detector, wrapped for the simulation.
struct NetsFrameDetector {
  /// `detect` and `model` set; the caller picks `with_oracle`, `pick` and `keep_fraction`.
  DetectorSourceParams params;
  std::string describe;  ///< The detector's one-line description.
  /// Each detection's end-to-end time, milliseconds, in call order.
  std::shared_ptr<std::vector<double>> frame_ms = std::make_shared<std::vector<double>>();

  int calls() const { return static_cast<int>(frame_ms->size()); }
  /// The mean time after the first detection (oneDNN builds its kernels in the first); the
  /// first's time when there is only one, 0 when none.
  double mean_ms_after_first() const;
};

/// Loads `model` (a checkpoint path) and wraps it. With an R-CenterNet head the detector also
/// fills DetectorOutput::fused: each grasp fused with its object's box (graspkit::FuseRankedGrasps, the
/// pipeline's rule, on the frame's segmentation; T = the angle-bin width).
/// @throws DataError when the model is missing or corrupt; std::invalid_argument for bad options.
NetsFrameDetector MakeNetsFrameDetector(const std::filesystem::path& model, const nets::DetectorOptions& options);

/// The detector's part of `sim trials --json`, after it ran (@pre calls() > 0): {"model",
/// "pick", "describe", "detections", "first_ms", "mean_ms" (mean_ms_after_first)}.
nlohmann::json NetsFrameDetectorJson(const NetsFrameDetector& detector);

/// "detector: DESCRIBE, M ms a frame after the first (F ms) over N frames\n". @pre calls() > 0.
std::string FormatNetsFrameDetector(const NetsFrameDetector& detector);

}  // namespace graspkit::sim
