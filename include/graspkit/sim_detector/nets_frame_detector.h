#pragma once
/// @file
/// The grasp detector the simulation runs (`sim trials --detector`): graspkit::nets' detector
/// behind sim::FrameDetector, the seam of graspkit/sim/grasp_source.h. Its own small target
/// (graspkit::sim_detector), so that the sim layer links no network and the nets layer no
/// simulator.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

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

/// Eq 11 applied to every ranked grasp: each takes θ2 of the best-ranked object box containing
/// its centre when |θ2 − θ1| ≤ `tolerance_deg` (modulo 180°), else keeps θ1. Order and scores
/// are kept, so a pick on the fused list picks the same grasp as on `ranked`.
std::vector<Grasp> FuseWithObjectBoxes(const std::vector<Grasp>& ranked, const std::vector<RotatedBox>& boxes,
                                       double tolerance_deg);

/// Loads `model` (a checkpoint path) and wraps it. With an R-CenterNet head the detector also
/// fills DetectorOutput::fused (FuseWithObjectBoxes, T = the angle-bin width).
/// @throws DataError when the model is missing or corrupt; std::invalid_argument for bad options.
NetsFrameDetector MakeNetsFrameDetector(const std::filesystem::path& model, const nets::DetectorOptions& options);

}  // namespace graspkit::sim
