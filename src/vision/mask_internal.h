#pragma once
// Internal to graspkit::vision's mask sources (object_masks.cpp, table_plane.cpp, colour_masks.cpp,
// background_mask.cpp): size text for messages, the ellipse kernel, the shared clean-up.

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "graspkit/vision/object_masks.h"

namespace graspkit::vision::internal {

inline std::string SizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }
inline std::string SizeText(const cv::Mat& m) { return SizeText(m.cols, m.rows); }

inline cv::Mat Ellipse(int size_px) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, {size_px, size_px}); }

// LabelComponents with the pixels of `cut` (when not empty) cleared after the opening and closing,
// so that the closing cannot join again what the cut separates.
ObjectMasks CleanAndLabel(const cv::Mat& binary, int opening_px, int min_area_px, const cv::Mat& cut);

}  // namespace graspkit::vision::internal
