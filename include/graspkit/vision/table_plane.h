#pragma once
/// @file
/// The table under the objects, from a depth image: RANSAC for the plane (sampled, in a central
/// window), a least-squares refit, an optional polynomial bow, and the objects as what stands above
/// it (ObjectMasksFromDepth). Cornell's depth images are ranges, read by CornellTablePlaneParams.

#include <cstdint>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "graspkit/core/camera.h"

namespace graspkit::vision {

struct ObjectMasks;  // object_masks.h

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

}  // namespace graspkit::vision
