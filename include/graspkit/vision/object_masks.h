#pragma once
/// @file
/// Object instance masks for stage 2's labels (SPEC §4) and the background suppression of §3:
/// objects as what stands above the table plane in a depth image, colour pseudo-masks for images
/// without depth, RGB background differencing with a morphological opening, and the rotated box
/// around each instance (cv::minAreaRect in RotatedBox's convention).

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "graspkit/core/camera.h"
#include "graspkit/core/rotated_box.h"

namespace graspkit::vision {

/// A Kinect-v1-like 640×480 camera: fx = fy = 585 px, (cx, cy) = (320, 240), no distortion: the
/// default of TablePlaneParams, for depth images that come without intrinsics (the plane fit needs
/// them only roughly right). The Cornell data set ships none, and its depth images are no Z
/// images: read them with CornellTablePlaneParams.
CameraIntrinsics KinectV1LikeIntrinsics();

/// What the numbers of a depth image measure.
enum class DepthValue {
  kZ,      ///< Z of the point in the camera frame (what RGB-D drivers write; eqs 3-4).
  kRange,  ///< Its distance from the camera centre along the pixel's ray, |p_C|.
};

/// How ObjectMasksFromDepth finds the table and what stands on it.
struct TablePlaneParams {
  /// Deprojects the depth image (eqs 3-4). @pre valid; width × height = the depth image's size.
  CameraIntrinsics camera = KinectV1LikeIntrinsics();
  DepthValue depth_value = DepthValue::kZ;  ///< How the depth image's values are read.
  /// A pixel is object when it stands more than this above the plane (towards the camera), m.
  /// @pre > 0.
  double height_threshold_m = 0.010;
  /// A pixel standing more than this above the plane is not an object on the table (a wall, a
  /// person, the camera's own mount), m; +inf keeps everything. @pre > height_threshold_m.
  double max_height_m = 0.30;
  double inlier_distance_m = 0.004;  ///< RANSAC inlier band (± about the plane), m. @pre > 0.
  int ransac_iterations = 200;       ///< @pre ≥ 1.
  /// RANSAC draws its planes from, and counts their support among, the samples in the central
  /// window of this fraction of the image's width and height; the refit and what stands on the
  /// plane use every sample. 1 = the whole image. Below 1 the table is the plane under the image's
  /// centre, where a camera aimed at it sees it, even when another plane (a floor around a raised
  /// platform) fills more of the frame. @pre in (0, 1].
  double ransac_window = 1.0;
  int sample_stride_px = 4;  ///< RANSAC and the refit use every n-th pixel of every n-th row. @pre ≥ 1.
  /// The plane must hold at least this fraction of the sampled valid pixels (of those in
  /// ransac_window). @pre in (0, 1].
  double min_inlier_fraction = 0.2;
  /// Measure heights from the plane bent by a polynomial of this degree in the pixel (u, v),
  /// fitted by least squares to the heights of the samples on it: for depth whose flat table is
  /// not quite flat (Cornell's bows by a few mm even with CornellTablePlaneParams' camera), so
  /// that the height threshold can be lower than the bow. 0 = the plane itself. TablePlane stays
  /// the plane. @pre in [0, 4].
  int bow_degree = 0;
  /// Neighbouring pixels whose depths differ by more than this lie on different surfaces: both
  /// are cleared after the clean-up, which cuts apart what touches in the image (a tall box and
  /// the wall behind it), m. +inf = no cut. @pre > 0.
  double depth_jump_m = 0.02;
  /// Keep only the objects that lie mostly (over half their area) inside the table's outline in
  /// the image: the convex hull of the largest connected group of plane inliers. What stands
  /// beside the table (a wall behind it, a person) is then no object.
  bool within_table = true;
  /// A hole (NaN, 0 or negative depth) at most this far from a valid pixel takes the class (object
  /// or not) of the nearest valid pixel; farther holes are background. 0 = holes are background.
  /// @pre ≥ 0.
  int fill_holes_px = 6;
  int opening_px = 5;      ///< Opening (then closing) kernel, an ellipse this wide; ≤ 1 = none. @pre ≥ 0.
  int min_area_px = 150;   ///< Smaller components are dropped. @pre ≥ 0.
  std::uint64_t seed = 0;  ///< RANSAC is deterministic for a seed.
};

/// TablePlaneParams for the depth images of the Cornell data set (`pcdNNNNd.tiff`), which hold no
/// Z: they were made from its point clouds as the distance sqrt(x² + y² + z²) of each point (then
/// in-painted), in a frame the data set does not document. Read as ranges through the pinhole
/// fx = fy = 470 px, (cx, cy) = (140, 680) — fitted to ten frames of folder 01, and nearly the
/// same for each — the table is flat to a median 0.75 mm; read as Z through the Kinect-like
/// camera it bows by over 10 mm and no 4 mm band holds a fifth of it. The few millimetres of bow
/// left are fitted (bow_degree 3), and the height threshold is 2.5 mm, since many of its objects
/// are flat (pens, glasses). docs/stage2.md has the numbers.
TablePlaneParams CornellTablePlaneParams();

/// The table plane n·p_C + d = 0 in the camera frame C, n a unit normal that points towards the
/// camera (so d > 0 is the camera's height above the plane).
struct TablePlane {
  Eigen::Vector3d normal_C = Eigen::Vector3d::UnitZ();
  double offset_m = 0.0;         ///< d, metres.
  /// Inliers of the final plane / sampled valid pixels (those in TablePlaneParams::ransac_window),
  /// [0, 1].
  double inlier_fraction = 0.0;
  /// Signed height of p_C above the plane (towards the camera), metres.
  double HeightOf(const Eigen::Vector3d& p_C) const { return normal_C.dot(p_C) + offset_m; }
};

/// Object instances of one image.
struct ObjectMasks {
  cv::Mat labels;                   ///< CV_32SC1: 0 background, 1..count objects by decreasing area.
  int count = 0;                    ///< Number of objects.
  std::vector<int> areas_px;        ///< areas_px[i] is the area of label i + 1, pixels.
  std::optional<TablePlane> plane;  ///< The table plane (ObjectMasksFromDepth only).
};

/// Objects as the connected regions that stand above the table plane: RANSAC on the valid pixels
/// (every sample_stride_px-th) deprojected as p.depth_value says, a least-squares refit on the
/// inliers, the plane's normal turned towards the camera; then every valid pixel whose height
/// (from the plane, less the bow when bow_degree > 0) lies in
/// (height_threshold_m, max_height_m] is object; holes near valid pixels take their nearest one's
/// class (fill_holes_px); LabelComponents cleans the whole up, the pixels at depth jumps are
/// cleared (depth_jump_m) and, with within_table, the components that lie mostly outside the
/// table are dropped.
/// @param depth_m CV_32FC1, metres; NaN, 0 and negative values are holes (background).
/// @throws std::invalid_argument when a parameter is out of range (names it).
/// @throws DataError when `depth_m` is empty or not CV_32FC1, its size differs from the camera's
///   (the message names both), it holds fewer than 10 sampled valid pixels, or no plane holds
///   min_inlier_fraction of them (the message says how many the best one held).
ObjectMasks ObjectMasksFromDepth(const cv::Mat& depth_m, const TablePlaneParams& p = {});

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

/// SPEC §3's background suppression.
struct BackgroundParams {
  double threshold = 30.0;  ///< Foreground when a channel differs by more than this (0-255). @pre ≥ 0.
  int opening_px = 5;       ///< Opening kernel (ellipse); ≤ 1 = none. @pre ≥ 0.
};

/// RGB background differencing (§2, ref 14): a pixel is foreground when some channel differs from
/// the background image by more than `threshold`; a morphological opening then removes the
/// speckle. Shadows are not removed (the paper says so too).
/// @returns CV_8UC1, 255 = foreground, 0 = background.
/// @throws DataError when an image is empty or not CV_8UC3, or the sizes differ ("background is
///   640x480, image is 320x240").
/// @throws std::invalid_argument for a negative threshold or opening.
cv::Mat BackgroundDifferenceMask(const cv::Mat& bgr, const cv::Mat& background,
                                 const BackgroundParams& p = {});

/// A copy of `bgr` with the background (mask == 0) set to `fill`.
/// @throws std::invalid_argument when `bgr` is not CV_8UC3, `mask` not CV_8UC1, or they differ in
///   size.
cv::Mat ApplyForegroundMask(const cv::Mat& bgr, const cv::Mat& mask, const cv::Scalar& fill);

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
