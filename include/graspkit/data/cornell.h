#pragma once
/// @file
/// The Cornell grasping data set: `pcdXXXXr.png` (RGB), `pcdXXXXd.tiff` (float32 depth, metres),
/// `pcdXXXXcpos.txt` / `pcdXXXXcneg.txt` (positive / negative rectangles, 4 lines "x y" each,
/// corners in order, first edge along the gripper opening).
///
/// Two layouts are read: the full data set (folders 01..10 under a root, `backgrounds/` ignored)
/// and a flat folder of samples (e.g. the 224×224 crops, which have no depth and no negatives).

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/core/grasp.h"

namespace graspkit {

/// Rectangles parsed from one label file.
struct RectangleFile {
  std::vector<Grasp> grasps;
  int skipped_nan = 0;  ///< Rectangles dropped because a corner was NaN or infinite.
};

/// Parses the text of a Cornell label file. Survives CRLF, trailing spaces and blank lines; an
/// empty text gives no rectangles.
/// @param what the file name used in error messages.
/// @throws DataError naming the file and line for a line that is not two numbers, or when the
///   number of corner lines is not a multiple of 4.
RectangleFile ParseCornellRectangles(const std::string& text, const std::string& what);

/// Reads and parses a label file. @throws DataError when it cannot be read or parsed.
RectangleFile ReadCornellRectangles(const std::filesystem::path& path);

/// One sample (an image id) of a Cornell folder.
struct CornellSample {
  std::string name;  ///< "pcd0100".
  int id = 0;        ///< 100.
  std::filesystem::path rgb;
  std::filesystem::path depth;     ///< Empty when the sample has no depth (crops).
  std::filesystem::path positive;  ///< cpos.txt.
  std::filesystem::path negative;  ///< Empty when the sample has no cneg.txt.
};

/// Finds every sample under `root`, sorted by id: either the full layout (numbered
/// sub-folders) or a flat folder. Every `pcdXXXXr.png` must have its `pcdXXXXcpos.txt`.
/// @throws DataError when `root` is not a folder, holds no sample, a label file is missing, or
///   the same id appears twice.
std::vector<CornellSample> ScanCornell(const std::filesystem::path& root);

/// The labels of a sample, NaN rectangles dropped and counted.
struct CornellLabels {
  std::vector<Grasp> positive;
  std::vector<Grasp> negative;
  int skipped_nan = 0;
};
CornellLabels LoadLabels(const CornellSample& sample);

/// Reads an image as 8-bit BGR (OpenCV order).
/// @throws DataError when the file is missing or cannot be decoded.
cv::Mat ReadRgbImage(const std::filesystem::path& path);

/// Reads a depth image as CV_32FC1 metres, checked to be `expected_size` when that is not empty.
/// @throws DataError when it is missing, cannot be decoded, is not single-channel float32, or
///   has the wrong size.
cv::Mat ReadDepthImage(const std::filesystem::path& path, cv::Size expected_size = {});

/// Reads the sample's RGB image as 8-bit BGR (OpenCV order).
/// @throws DataError when the file is missing, corrupt or not a 3-channel image.
cv::Mat ReadRgb(const CornellSample& sample);

/// Reads the sample's depth as CV_32FC1 metres, checked to be the RGB image's size
/// (`expected_size`, when not empty). @throws DataError when the sample has no depth, or as
/// ReadDepthImage.
cv::Mat ReadDepth(const CornellSample& sample, cv::Size expected_size = {});

/// Parses "pcd0123" (or a file name starting with it) into 123; -1 when it is not one.
int CornellIdFromName(const std::string& name);

}  // namespace graspkit
