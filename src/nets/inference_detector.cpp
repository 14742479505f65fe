#include "graspkit/nets/inference_detector.h"


namespace graspkit::nets {

std::unique_ptr<GraspDetector> CreateInferenceDetector(const std::filesystem::path& checkpoint,
                                                       const InferenceOptions& options) {
  return WithZoom(WithTestTimeAugmentation(CreateGraspDetector(checkpoint, options.detector), options.tta),
                  options.zoom);
}

InferenceOptions AccurateInference(const DetectorOptions& detector) {
  InferenceOptions o;
  o.detector = detector;
  o.tta = TtaMode::kFlips;
  o.zoom.mode = ZoomMode::kPool;
  return o;
}

std::string ScoredVariantName(const std::string& chooser, const InferenceOptions& options) {
  std::string name = chooser;
  const auto add = [&name](const std::string& lever) { name = (name.empty() ? "stage1" : name) + lever; };
  if (options.tta != TtaMode::kNone) add("+tta-" + ToString(options.tta));
  if (options.zoom.mode != ZoomMode::kNone) add("+zoom-" + ZoomName(options.zoom));
  return name;
}

}  // namespace graspkit::nets
