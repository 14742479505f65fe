#include "graspkit/nets/inference_detector.h"

#include <cstdio>

namespace graspkit::nets {

std::unique_ptr<GraspDetector> CreateInferenceDetector(const std::filesystem::path& checkpoint,
                                                       const InferenceOptions& options) {
  return WithZoom(WithTestTimeAugmentation(CreateGraspDetector(checkpoint, options.detector), options.tta),
                  options.zoom);
}

std::string ScoredVariantName(const std::string& chooser, const InferenceOptions& options) {
  std::string name = chooser;
  const auto add = [&name](const std::string& lever) { name = (name.empty() ? "stage1" : name) + lever; };
  if (options.tta != TtaMode::kNone) add("+tta-" + ToString(options.tta));
  if (options.zoom.mode != ZoomMode::kNone) add("+zoom-" + ZoomName(options.zoom));
  if (options.detector.box_voting_iou >= 0) {
    char vote[40];  // six digits: results scored at 0.301 and 0.304 are not taken for each other
    std::snprintf(vote, sizeof vote, "+vote%g", options.detector.box_voting_iou);
    add(vote);
  }
  return name;
}

}  // namespace graspkit::nets
