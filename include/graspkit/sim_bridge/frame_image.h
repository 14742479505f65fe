#pragma once
/// @file
/// A rendered simulator frame (graspkit/sim/renderer.h) as OpenCV images, for the detector and
/// for writing pictures. Part of graspkit::sim_bridge (sim + OpenCV).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "graspkit/core/camera.h"
#include "graspkit/core/grasp.h"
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

/// Writes `frame` into `dir` (created if missing) in the layout every graspkit command reads:
/// r.png (colour), d.tiff (float32 depth, metres), mask.png (0 background, k + 1 object k, 255
/// the robot), camera.json (intrinsics `K`), X_BC.json (the camera in the robot base),
/// grasp.json and grasp.png (`grasp`, drawn on the colour image). Each file is written
/// atomically; every one is encoded before the first is written.
/// @returns the paths written, in that order.
/// @throws DataError naming a file that cannot be written; std::invalid_argument as BgrImageOf.
std::vector<std::filesystem::path> WriteFrameFolder(const std::filesystem::path& dir, const RenderedFrame& frame,
                                                    const CameraIntrinsics& K, const Eigen::Isometry3d& X_BC,
                                                    const Grasp& grasp);

}  // namespace graspkit::sim
