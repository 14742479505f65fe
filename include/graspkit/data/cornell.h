#pragma once
/// @file
/// The Cornell grasping data set: `pcdXXXXr.png` (RGB), `pcdXXXXd.tiff` (float32 depth, metres),
/// `pcdXXXXcpos.txt` / `pcdXXXXcneg.txt` (positive / negative rectangles, 4 lines "x y" each,
/// corners in order, first edge along the gripper opening).
///
/// Two layouts are read: the full data set (folders 01..10 under a root, `backgrounds/` ignored)
/// and a flat folder of samples (e.g. the 224×224 crops, which have no depth and no negatives).

#include <filesystem>
#include <optional>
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

/// The pcdXXXXr.png images of one folder (not its sub-folders), sorted by id: ScanCornell's images
/// without its labels (no label file is needed), as `dataset masks` reads them.
/// @throws DataError when `dir` is not a folder or holds no pcdXXXXr.png.
std::vector<std::filesystem::path> ListCornellImages(const std::filesystem::path& dir);

/// The samples of several folders pooled: ScanCornell of each, in the order given.
/// @throws DataError as ScanCornell, or when a sample name appears in two folders (the message
///   names both images), or when `roots` is empty.
std::vector<CornellSample> ScanCornellFolders(const std::vector<std::filesystem::path>& roots);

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

/// How ReadDepthImage turns the stored values into metres.
struct DepthReadOptions {
  /// Metres per stored unit: 0.001 for the 16-bit millimetre PNGs of RealSense, Azure Kinect and
  /// ROS drivers. 0 = not given: float32 images are then metres and 16-bit images are refused.
  /// @pre 0, or finite and > 0.
  double scale = 0.0;
  /// How messages name the scale; a command line passes its flag ("--depth-scale").
  std::string scale_name = "the depth scale";
};

/// Reads a depth image as CV_32FC1 metres, checked to be `expected_size` when that is not empty.
/// A single-channel float32 image (TIFF) holds metres, or, with options.scale, units of that
/// many metres; a single-channel 16-bit image (PNG) needs options.scale. 0 stays 0 (no reading)
/// and NaN stays NaN.
/// @throws std::invalid_argument when options.scale is neither 0 nor finite and > 0.
/// @throws DataError when the file is missing or cannot be decoded; when it is 16-bit without a
///   scale (`<path>: 16-bit depth needs <scale_name> (metres per unit, e.g. 0.001 for
///   millimetres)`); when it is of another type (say, 3-channel); or has the wrong size.
cv::Mat ReadDepthImage(const std::filesystem::path& path, cv::Size expected_size = {},
                       const DepthReadOptions& options = {});

/// What CheckDepthImage finds in a depth image.
struct DepthImageStats {
  long pixels = 0;                       ///< All pixels of the image.
  long invalid = 0;                      ///< Pixels that are not finite or ≤ 0 (0 = no reading).
  double invalid_fraction = 0.0;         ///< invalid / pixels, in [0, 1].
  std::optional<double> median_valid_m;  ///< Median of the valid depths, metres; empty when none.
};

/// Counts the invalid pixels of a depth image in metres and takes the median of the others.
/// @throws std::invalid_argument when `depth_m` is empty or not CV_32FC1.
DepthImageStats CheckDepthImage(const cv::Mat& depth_m);

/// Median depths a table-top RGB-D camera can see, metres: outside (min, max) the scale is wrong.
inline constexpr double kMinPlausibleDepthM = 0.05;
inline constexpr double kMaxPlausibleDepthM = 20.0;

/// Judges the depth image `what` from its statistics, read with `options`.
/// @returns a one-line warning when more than half the pixels are invalid (the grasps there get
///   no depth), else an empty string.
/// @throws DataError when no pixel is valid, or the median valid depth lies outside
///   (kMinPlausibleDepthM, kMaxPlausibleDepthM): the message names the median and the scale, and
///   the power-of-ten scale that would bring the median near 1 m
///   (`d.png: median depth 523 m at depth scale 1 (metres per unit): is --depth-scale right?
///   0.001 would make it 0.523 m (0.001 converts millimetres)`).
std::string CheckDepthPlausible(const DepthImageStats& stats, const std::string& what,
                                const DepthReadOptions& options = {});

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
