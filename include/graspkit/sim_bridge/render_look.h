#pragma once
/// @file
/// `graspkit sim render`: the overhead camera's view of objects laid out on the platform
/// (graspkit/sim/layout.h's grid), written as a picture, and optionally as a Cornell-style frame
/// folder, the empty cell's picture and the frames of the oracle's grasp. Part of
/// graspkit::sim_bridge.

#include <filesystem>
#include <string>
#include <vector>

#include "graspkit/core/grasp.h"
#include "graspkit/sim/layout.h"
#include "graspkit/sim/scene.h"

namespace graspkit::sim {

/// What RenderLook renders and writes.
struct RenderLookParams {
  SceneParams scene;                   ///< The cell; its objects are replaced by `objects` on `grid`.
  std::vector<std::string> objects;    ///< Built-in objects. @pre not empty.
  GridParams grid;                     ///< Where they stand (one object: at grid.origin).
  std::filesystem::path image;         ///< The colour picture (PNG). @pre not empty.
  std::filesystem::path frames;        ///< If set, WriteFrameFolder's frame with the oracle's grasp. @pre an existing folder.
  std::filesystem::path background;    ///< If set, the same cell without the objects (PNG).
  std::filesystem::path trial_frames;  ///< If set, the oracle's grasp run and rendered here. @pre an existing folder.
  double fps = 10.0;                   ///< Frames a second of trial_frames. @pre > 0.
};

/// What RenderLook wrote.
struct RenderLookResult {
  std::vector<std::string> written;  ///< Paths (the trial's as "DIR/frame_*.png (N frames, grasp OUTCOME)").
  Grasp oracle_grasp;                ///< OracleGrasp of the first object.
  double render_wall_s = 0;          ///< The one render's wall time.
  std::string trial_outcome;         ///< ToString(TrialOutcome) when trial_frames is set, empty otherwise.
};

/// The objects' placements on the grid.
/// @throws std::invalid_argument for an unknown object or as GridLayout.
std::vector<ObjectPlacement> GridPlacements(const std::vector<std::string>& objects, const GridParams& grid);

/// Lays out, settles (0.3 s), renders and writes.
/// @throws std::invalid_argument as GridPlacements; DataError as Renderer or for an output that
///   cannot be written.
RenderLookResult RenderLook(const RenderLookParams& params);

}  // namespace graspkit::sim
