#pragma once
/// @file
/// A rendered simulator frame (graspkit/sim/renderer.h) as OpenCV images, for the detector and
/// for writing pictures. Part of graspkit::sim_detector (sim + OpenCV).

#include <opencv2/core.hpp>

#include "graspkit/sim/renderer.h"

namespace graspkit::sim {

/// The frame's colour as an 8-bit BGR image (a copy). @throws std::invalid_argument when the
/// frame's buffers do not match its size.
cv::Mat BgrImageOf(const RenderedFrame& frame);

/// The frame's depth as a CV_32FC1 image in metres (a copy). @throws as BgrImageOf.
cv::Mat DepthImageOf(const RenderedFrame& frame);

/// The frame's segmentation as a CV_8UC1 label image (a copy; 0 background, k + 1 object k,
/// 255 the robot). @throws as BgrImageOf.
cv::Mat LabelImageOf(const RenderedFrame& frame);

}  // namespace graspkit::sim
