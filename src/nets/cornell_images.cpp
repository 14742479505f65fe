#include "graspkit/nets/cornell_images.h"

#include <algorithm>
#include <cmath>

#include "graspkit/core/error.h"
#include "graspkit/data/cornell.h"
#include "graspkit/data/splits.h"
#include "graspkit/vision/object_masks.h"

#include <opencv2/imgcodecs.hpp>

namespace graspkit::nets {

std::vector<LabeledImage> LoadCornellImages(const std::vector<std::string>& folders, const FolderLoaded& on_folder,
                                            ImagePixels pixels) {
  std::vector<LabeledImage> out;
  for (const std::string& dir : folders) {
    const std::vector<CornellSample> samples = ScanCornell(dir);
    std::string group = std::filesystem::path(dir).lexically_normal().filename().string();
    if (group.empty()) group = std::filesystem::path(dir).lexically_normal().parent_path().filename().string();
    for (const CornellSample& s : samples) {
      LabeledImage im;
      im.name = s.name;
      im.id = s.id;
      im.group = group;
      im.file = s.rgb;
      im.depth = s.depth;
      if (pixels == ImagePixels::kDecoded) im.bgr = ReadRgb(s);
      im.grasps = LoadLabels(s).positive;
      out.push_back(std::move(im));
    }
    if (on_folder) on_folder(dir, samples.size());
  }
  return out;
}

ObjectMaskSource ParseObjectMaskSource(const std::string& name) {
  if (name == "none") return ObjectMaskSource::kNone;
  if (name == "auto") return ObjectMaskSource::kAuto;
  if (name == "colour") return ObjectMaskSource::kColour;
  if (name == "depth") return ObjectMaskSource::kDepth;
  throw std::invalid_argument("object masks: expected \"none\", \"auto\", \"colour\" or \"depth\", got \"" + name +
                              "\"");
}

std::filesystem::path ObjectMaskFileFor(const std::filesystem::path& rgb) {
  std::string stem = rgb.stem().string();  // pcd0100r
  if (!stem.empty() && stem.back() == 'r') stem.pop_back();
  return rgb.parent_path() / (stem + "mask.png");
}

ObjectMaskCounts AttachObjectMasks(std::vector<LabeledImage>& images, ObjectMaskSource source) {
  ObjectMaskCounts counts;
  for (LabeledImage& im : images) {
    im.object_labels.release();
    if (source == ObjectMaskSource::kNone) {
      ++counts.without;
      continue;
    }
    if (source == ObjectMaskSource::kAuto && !im.file.empty()) {
      const std::filesystem::path file = ObjectMaskFileFor(im.file);
      std::error_code ec;
      if (std::filesystem::exists(file, ec)) {
        const cv::Mat raw = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
        GRASPKIT_CHECK_DATA(!raw.empty() && raw.channels() == 1 && (raw.depth() == CV_8U || raw.depth() == CV_16U),
                            file.string(), ": not a readable 8- or 16-bit single-channel label image");
        const cv::Size size = PixelsOf(im).size();
        GRASPKIT_CHECK_DATA(raw.size() == size, file.string(), " is ", raw.cols, "x", raw.rows, ", its image ",
                            size.width, "x", size.height);
        raw.convertTo(im.object_labels, CV_32S);
        ++counts.from_file;
        continue;
      }
    }
    if (source == ObjectMaskSource::kDepth) {
      if (im.depth.empty()) {
        ++counts.without;
        continue;
      }
      const cv::Mat depth = cv::imread(im.depth.string(), cv::IMREAD_UNCHANGED);
      GRASPKIT_CHECK_DATA(!depth.empty() && depth.type() == CV_32FC1, im.depth.string(),
                          ": not a readable float32 depth image");
      try {
        im.object_labels = vision::ObjectMasksFromDepth(depth, vision::CornellTablePlaneParams()).labels;
        ++counts.from_depth;
      } catch (const DataError&) {
        ++counts.without;  // no table plane in this depth image
      }
      continue;
    }
    im.object_labels = vision::ObjectMasksFromColour(PixelsOf(im)).labels;
    ++counts.from_colour;
  }
  return counts;
}

cv::Mat PixelsOf(const LabeledImage& image) {
  if (!image.bgr.empty()) return image.bgr;
  GRASPKIT_CHECK_ARG(!image.file.empty(), "image ", image.name, " has neither pixels nor a file");
  return ReadRgbImage(image.file);
}

std::vector<int> ImageIds(const std::vector<LabeledImage>& images) {
  std::vector<int> ids;
  ids.reserve(images.size());
  for (const LabeledImage& im : images) ids.push_back(im.id);
  return ids;
}

std::vector<std::string> ImageGroups(const std::vector<LabeledImage>& images) {
  std::vector<std::string> groups;
  groups.reserve(images.size());
  for (const LabeledImage& im : images) groups.push_back(im.group);
  return groups;
}

std::vector<LabeledImage> SubsetImages(const std::vector<LabeledImage>& images, const std::vector<int>& indices) {
  std::vector<LabeledImage> out;
  out.reserve(indices.size());
  for (int i : indices) {
    GRASPKIT_CHECK_ARG(i >= 0 && static_cast<std::size_t>(i) < images.size(), "image index ", i,
                       " is outside the ", images.size(), " images");
    out.push_back(images[i]);
  }
  return out;
}

TrainMonitorSplit SplitForTraining(const std::vector<LabeledImage>& images, double val_fraction,
                                   const std::string& split, std::uint64_t seed, int monitor_images) {
  GRASPKIT_CHECK_ARG(val_fraction >= 0 && val_fraction <= 0.5, "validation fraction must be in [0, 0.5], got ",
                     val_fraction);
  GRASPKIT_CHECK_ARG(monitor_images >= 0, "monitor images must be >= 0, got ", monitor_images);
  TrainMonitorSplit out;
  if (val_fraction > 0) {
    const int k = std::max(2, static_cast<int>(std::lround(1.0 / val_fraction)));
    const Fold fold = MakeFolds(ImageIds(images), k, ParseSplitKind(split), seed, ImageGroups(images)).front();
    out.train = SubsetImages(images, fold.train);
    out.monitor = SubsetImages(images, fold.test);
    out.monitor_name = "val";
    return out;
  }
  out.train = images;
  out.monitor_name = "train";
  const int m = std::min<int>(monitor_images, static_cast<int>(images.size()));
  for (int i = 0; i < m; ++i) out.monitor.push_back(images[static_cast<size_t>(i) * images.size() / m]);
  return out;
}

}  // namespace graspkit::nets
