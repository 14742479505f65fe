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
  std::filesystem::path depth; ///< Its depth image (metres, float TIFF), when the sample has one.
  std::vector<Grasp> grasps;  ///< Positive rectangles, original pixels.
  /// Object instances for the stage-2 heads (CV_32SC1, original pixels: 0 background, k > 0 object
  /// k). Empty: no mask for this image, which then adds no segmentation or R-CenterNet loss.
  cv::Mat object_labels;
};

}  // namespace graspkit::nets
