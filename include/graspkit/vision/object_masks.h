#pragma once
/// @file
/// Object instance masks for stage 2's labels (SPEC §4): the instances of one image as a label
/// image, the clean-up every source of masks shares (LabelComponents), their IoU, the rotated box
/// around each instance (cv::minAreaRect in RotatedBox's convention) and an overlay to check them
/// by eye. The sources of masks have their own headers, which this one also brings in:
/// table_plane.h (what stands above the table in a depth image), colour_masks.h (colour
/// pseudo-masks) and background_mask.h (SPEC §3's background differencing).

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/core/rotated_box.h"
#include "graspkit/vision/table_plane.h"

namespace graspkit::vision {

/// Object instances of one image.
struct ObjectMasks {
  cv::Mat labels;                   ///< CV_32SC1: 0 background, 1..count objects by decreasing area.
  int count = 0;                    ///< Number of objects.
  std::vector<int> areas_px;        ///< areas_px[i] is the area of label i + 1, pixels.
  std::optional<TablePlane> plane;  ///< The table plane (ObjectMasksFromDepth only).
};

/// The clean-up both methods share: a morphological opening then a closing (ellipse kernel of
/// opening_px; ≤ 1 = none), 8-connected components, those smaller than min_area_px dropped, and
/// the rest relabelled 1..count by decreasing area (ties in the order of their first pixel).
/// @param binary CV_8UC1, non-zero = foreground.
/// @throws std::invalid_argument when `binary` is empty or not CV_8UC1, or opening_px or
///   min_area_px is negative.
ObjectMasks LabelComponents(const cv::Mat& binary, int opening_px, int min_area_px);

/// Intersection over union of two foreground masks (any non-zero pixel is foreground); 1 when both
/// are empty.
/// @throws std::invalid_argument when they differ in size, or one is empty or neither CV_8UC1 nor
///   CV_32SC1.
double MaskIoU(const cv::Mat& a, const cv::Mat& b);

/// The smallest rotated rectangle around each instance (cv::minAreaRect of its pixel centres,
/// each side grown by 1 px to cover the pixels themselves), in RotatedBox's convention: w is the
/// long side (the object's axis), θ its direction (counter-clockwise on screen, [−π/2, π/2)),
/// score 0. Element i is label i + 1 (a label without pixels gets a box with a NaN centre).
/// Independent of OpenCV's own angle convention (which changed in 4.5.1): the box is rebuilt from
/// the rectangle's corners.
/// @throws std::invalid_argument when masks.labels is not CV_32SC1 (or empty while count > 0).
std::vector<RotatedBox> ObjectBoxes(const ObjectMasks& masks);

/// ObjectBoxes of an instance-label image (CV_32SC1: 0 background, k > 0 object k), its labels
/// 1..max taken as the objects (a label without pixels gets a box with a NaN centre).
std::vector<RotatedBox> ObjectBoxesOfLabels(const cv::Mat& labels);

/// `bgr` with each object tinted in a colour of its own (mixed `alpha` of it into the pixel) and
/// its ObjectBoxes rectangle drawn: for checking masks by eye.
/// @throws std::invalid_argument when `bgr` is not CV_8UC3, the labels not CV_32SC1 of its size,
///   or alpha is outside [0, 1].
cv::Mat MaskOverlay(const cv::Mat& bgr, const ObjectMasks& masks, double alpha = 0.5);

}  // namespace graspkit::vision

// The sources of masks, for the callers that include this header for them (after ObjectMasks, which
// colour_masks.h needs).
#include "graspkit/vision/background_mask.h"
#include "graspkit/vision/colour_masks.h"
