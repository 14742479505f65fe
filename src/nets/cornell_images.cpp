#include "graspkit/nets/cornell_images.h"

#include "graspkit/core/error.h"
#include "graspkit/data/cornell.h"

namespace graspkit::nets {

std::vector<LabeledImage> LoadCornellImages(const std::vector<std::string>& folders, const FolderLoaded& on_folder) {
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
      im.bgr = ReadRgb(s);
      im.grasps = LoadLabels(s).positive;
      out.push_back(std::move(im));
    }
    if (on_folder) on_folder(dir, samples.size());
  }
  return out;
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

}  // namespace graspkit::nets
