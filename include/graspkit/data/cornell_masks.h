#pragma once
/// @file
/// Object masks of a folder of Cornell-style frames, for stage 2's labels (`graspkit dataset
/// masks`): what stands above the table in each depth image, what differs from the table in
/// colour, or both with the colour masks' IoU against the depth ones.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/vision/object_masks.h"

namespace graspkit {

/// Where the masks of MaskCornellImages come from.
enum class MaskMethod {
  kDepth,   ///< vision::ObjectMasksFromDepth; images without depth are skipped.
  kColour,  ///< vision::ObjectMasksFromColour of every image.
  /// The depth masks, and the colour masks beside them with their IoU against the depth ones;
  /// the colour masks alone for an image without depth.
  kBoth,
};
/// "depth", "colour", "both". @throws std::invalid_argument naming any other name.
MaskMethod ParseMaskMethod(const std::string& name);
std::string MaskMethodName(MaskMethod method);

/// What MaskCornellImages runs.
struct CornellMaskParams {
  MaskMethod method = MaskMethod::kDepth;
  /// The depth masks' table plane: the Cornell depth images' own camera by default.
  vision::TablePlaneParams plane = vision::CornellTablePlaneParams();
  vision::ColourMaskParams colour;
};

/// One image's masks.
struct ImageMasksReport {
  std::string image;                       ///< "pcd0100".
  MaskMethod method = MaskMethod::kDepth;  ///< kDepth or kColour: which masks were written as the labels.
  int objects = 0;
  std::vector<int> areas_px;                    ///< As vision::ObjectMasks.
  std::optional<double> plane_inlier_fraction;  ///< With depth masks.
  /// With both kinds of masks: the colour masks' object count and their IoU against the depth ones.
  std::optional<int> colour_objects;
  std::optional<double> colour_iou;
};

/// An image that could not be masked, and why (one line).
struct ImageMaskFailure {
  std::string image;
  std::string reason;
};

/// What MaskCornellImages did, image by image, and in total.
struct CornellMasksReport {
  int images = 0;  ///< Images given.
  std::vector<ImageMasksReport> masked;
  std::vector<std::string> skipped_no_depth;  ///< kDepth only: the images without pcdNNNNd.tiff.
  std::vector<ImageMaskFailure> failed;       ///< Images whose data could not be read or masked.
  int by_depth = 0, by_colour = 0, objects = 0;
  int iou_images = 0;          ///< Images with both kinds of masks.
  double mean_colour_iou = 0;  ///< Over those images; 0 when there is none.
};

/// Masks each image (ListCornellImages gives a folder's; with its pcdNNNNd.tiff beside it, Cornell's metres,
/// when there is one) and writes into `out_dir`, atomically: pcdNNNNmask.png (16-bit instance labels, 0 =
/// background) and pcdNNNNoverlay.png; with kBoth and depth also pcdNNNNcolourmask.png and
/// pcdNNNNcolouroverlay.png. An image whose data cannot be read, masked or written is reported in
/// `failed` and the others go on; none masked at all is a report with nothing in `masked`.
/// @pre `out_dir` is a folder (PrepareOutputFolder).
/// @throws std::invalid_argument for bad params.
CornellMasksReport MaskCornellImages(const std::vector<std::filesystem::path>& images,
                                     const std::filesystem::path& out_dir,
                                     const CornellMaskParams& params = {});

/// The report as `dataset masks --json` prints it (less "output" and "method"): images,
/// by_depth, by_colour, objects, skipped_no_depth, failed [{image, reason}], mean_colour_iou (null
/// without both kinds of masks), iou_images, per_image [{image, method, objects, areas_px[,
/// plane_inlier_fraction][, colour_objects, colour_iou]}].
nlohmann::json CornellMasksReportToJson(const CornellMasksReport& report);

/// The report as `dataset masks` prints it: a line per image with both kinds of masks, then the
/// totals, ending "to OUT_DIR[; colour vs depth mask IoU: mean M over N image(s)]\n".
std::string FormatCornellMasksReport(const CornellMasksReport& report, const std::string& out_dir);

}  // namespace graspkit
