#pragma once
/// @file
/// An image with its ground-truth grasps: what training and evaluation consume. Training holds
/// the pixels in memory; evaluation may stream them from `file` (nets::PixelsOf).

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/core/grasp.h"

namespace graspkit::nets {

struct LabeledImage {
  std::string name;           ///< "pcd0100".
  int id = -1;                ///< Cornell image id: full frames and crops of one scene share it.
  std::string group;          ///< Where it came from (the folder), for per-source accuracy.
  cv::Mat bgr;                ///< 8-bit BGR, original pixels; empty when streamed from `file`.
  std::filesystem::path file; ///< The colour image on disk (set by LoadCornellImages).
  std::vector<Grasp> grasps;  ///< Positive rectangles, original pixels.
};

}  // namespace graspkit::nets
