#pragma once
/// @file
/// Colour pseudo-masks for images without depth: the objects as the holes in the table's colour.

#include <opencv2/core.hpp>

#include "graspkit/vision/object_masks.h"

namespace graspkit::vision {

/// How ObjectMasksFromColour tells an object from the table. The defaults were chosen on Cornell's
/// folder 01 against its depth masks (docs/stage2.md).
struct ColourMaskParams {
  /// A pixel differs from the table in colour when its CIE a*b* chroma distance from the table
  /// colour exceeds this (OpenCV's 8-bit Lab units, where a*, b* span 0..255). @pre > 0.
  double chroma_delta = 8.0;
  /// ... or when it is darker than the table by more than this in L* (0..255 units). Shadows are
  /// darker too: this trades shadows for dark objects on a white table. @pre > 0.
  double darker_delta = 40.0;
  /// ... or lighter by more than this. @pre > 0.
  double lighter_delta = 40.0;
  int opening_px = 5;     ///< As LabelComponents. @pre ≥ 0.
  int min_area_px = 150;  ///< As LabelComponents. @pre ≥ 0.
};

/// Pseudo-masks for images without depth (Cornell's table is white or light grey): the table
/// colour is the median L*a*b* of the image's central half; the table region is the largest
/// connected region of table-coloured pixels, and the objects are the holes in it (the
/// pixels that differ from the table colour and that the table surrounds), cleaned up by
/// LabelComponents. Objects that touch the table's edge or the image border are lost.
/// @throws std::invalid_argument when `bgr` is empty or not CV_8UC3, or a parameter is out of range.
ObjectMasks ObjectMasksFromColour(const cv::Mat& bgr, const ColourMaskParams& p = {});

}  // namespace graspkit::vision
