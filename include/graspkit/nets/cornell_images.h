#pragma once
/// @file
/// Cornell folders loaded as LabeledImage lists (what training and evaluation consume), and the
/// index helpers that splits (data/splits.h) need. No LibTorch here.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "graspkit/nets/labeled_image.h"

namespace graspkit::nets {

/// Called after each folder is loaded, with the folder as given and its image count.
using FolderLoaded = std::function<void(const std::string& folder, std::size_t images)>;

/// Whether LoadCornellImages decodes the pixels now (training: every epoch reads them) or leaves
/// them on disk for PixelsOf to decode one at a time (evaluation: memory bounded by one image,
/// whatever the data set's size).
enum class ImagePixels { kDecoded, kStreamed };

/// Every sample of each Cornell folder (full layout or flat crop folders; data/cornell.h), in
/// folder order then the folder's sample order: its RGB image (8-bit BGR; with kStreamed only
/// its path) and positive rectangles. LabeledImage::group is the folder's last path component
/// ("01"; a trailing '/' is ignored).
/// @throws DataError when a folder cannot be scanned, or an image or label file is unreadable
///   (with kStreamed an unreadable image is found when PixelsOf decodes it).
std::vector<LabeledImage> LoadCornellImages(const std::vector<std::string>& folders,
                                            const FolderLoaded& on_folder = {},
                                            ImagePixels pixels = ImagePixels::kDecoded);

/// Where the stage-2 heads' object masks come from (AttachObjectMasks).
enum class ObjectMaskSource {
  kNone,    ///< No masks: stage-1 training only.
  /// A mask file beside the image (`pcdNNNNmask.png`: 8- or 16-bit instance labels, 0
  /// background: what `graspkit synth` and `graspkit dataset masks` write), else the colour
  /// pseudo-masks. On Cornell the colour masks put 92.6 % of the positive grasp centres on an
  /// object against the depth masks' 61.9 % (docs/stage2.md), so they are the default there.
  kAuto,
  kColour,  ///< vision::ObjectMasksFromColour of every image (a light, plain table).
  /// vision::ObjectMasksFromDepth of every image with depth (CornellTablePlaneParams: the files
  /// hold ranges, not Z); none for the others.
  kDepth,
};
/// "none" | "auto" | "colour" | "depth". @throws std::invalid_argument naming the value.
ObjectMaskSource ParseObjectMaskSource(const std::string& name);

/// How many images got a mask, and from where.
struct ObjectMaskCounts {
  int from_file = 0, from_colour = 0, from_depth = 0, without = 0;
};

/// Fills LabeledImage::object_labels (CV_32SC1, the image's size) of every image that has a
/// mask source (decoding streamed images where the source needs the pixels). An image where the
/// source finds no object keeps an all-background mask (it still teaches "no object here"); one
/// where the depth fit finds no table gets none.
/// @throws DataError when a mask file is unreadable or of another size than its image, or a
///   depth image is unreadable.
ObjectMaskCounts AttachObjectMasks(std::vector<LabeledImage>& images, ObjectMaskSource source);

/// The mask file AttachObjectMasks looks for beside `rgb` (`pcd0100r.png` → `pcd0100mask.png`).
std::filesystem::path ObjectMaskFileFor(const std::filesystem::path& rgb);

/// The image's pixels: LabeledImage::bgr when held, else `file` decoded now (8-bit BGR).
/// @throws DataError when the file cannot be decoded; std::invalid_argument when the image has
///   neither pixels nor a file.
cv::Mat PixelsOf(const LabeledImage& image);

/// LabeledImage::id of each image, in order (MakeFolds' `ids`).
std::vector<int> ImageIds(const std::vector<LabeledImage>& images);
/// LabeledImage::group of each image, in order (MakeFolds' `sources`).
std::vector<std::string> ImageGroups(const std::vector<LabeledImage>& images);
/// images[i] for each i of `indices`, in that order.
/// @throws std::invalid_argument for an index outside `images`.
std::vector<LabeledImage> SubsetImages(const std::vector<LabeledImage>& images, const std::vector<int>& indices);

/// The images a training run learns from and the ones whose accuracy it logs.
struct TrainMonitorSplit {
  std::vector<LabeledImage> train, monitor;
  std::string monitor_name;  ///< "val" (held out) or "train" (a training-set score, named so).
};

/// With `val_fraction` > 0: one fold of k = round(1 / val_fraction) (at least 2) by `split`
/// (graspkit/data/splits.h, seeded) is held out as "val". Otherwise every image trains and
/// `monitor_images` of them, evenly spread, are the "train" monitor.
/// @throws std::invalid_argument for val_fraction outside [0, 0.5] or monitor_images < 0.
TrainMonitorSplit SplitForTraining(const std::vector<LabeledImage>& images, double val_fraction,
                                   const std::string& split, std::uint64_t seed, int monitor_images);

}  // namespace graspkit::nets
