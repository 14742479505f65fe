#pragma once
/// @file
/// A contact sheet of grasp crops: per tile, an image cropped around a ground-truth rectangle
/// (green) with a predicted one (red) and a caption strip; `graspkit eval --misses` draws the
/// worst misses with it.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "graspkit/core/grasp.h"

namespace graspkit {

/// One tile: `bgr` (8-bit, 3 channels) cropped around `ground_truth`, wide enough to hold
/// `prediction` too.
struct ContactTile {
  cv::Mat bgr;
  Grasp ground_truth;
  std::optional<Grasp> prediction;   ///< None: only the ground truth is drawn.
  std::vector<std::string> caption;  ///< Lines under the crop (at most 3 are drawn).
};

struct ContactSheetParams {
  int tile_px = 220;  ///< Side of each square crop, pixels. @pre in [32, 2048].
  int columns = 6;    ///< Tiles per row. @pre ≥ 1.
  /// The crop's side is at least this many times the ground truth's larger side. @pre > 0.
  double context = 3.0;
};

/// The tiles row by row, each a crop of side `tile_px` and a caption strip of 3 text lines; the
/// crop is scaled so the ground truth and the prediction's corners fit with a margin, and parts
/// outside the image are grey. Empty for no tiles.
/// @throws std::invalid_argument for bad params, an empty or non-BGR tile image, or a non-finite
///   ground truth (naming the tile).
cv::Mat DrawContactSheet(const std::vector<ContactTile>& tiles, const ContactSheetParams& params = {});

}  // namespace graspkit
