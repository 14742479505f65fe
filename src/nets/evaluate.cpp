#include "graspkit/nets/evaluate.h"

#include "graspkit/nets/cornell_images.h"

namespace graspkit::nets {

EvaluationResult Evaluate(GraspDetector& detector, const std::vector<LabeledImage>& images,
                          const std::function<void(int, int)>& progress) {
  EvaluationResult r;
  double model_ms = 0, total_ms = 0;
  int timed = 0;
  const int total = static_cast<int>(images.size());
  for (int i = 0; i < total; ++i) {
    const LabeledImage& image = images[i];
    if (image.grasps.empty()) {
      // Not scored (no ground truth), counted: no need to run the detector for it.
      r.overall.AddTop1(nullptr, image.grasps);  // counted in overall.no_ground_truth()
    } else {
      DetectionTiming timing;
      // One image's pixels at a time: streamed images are decoded here and freed after it.
      const std::vector<Grasp> ranked = detector.DetectTimed(PixelsOf(image), &timing);
      const Top1Score score = r.overall.AddTop1(&ranked, image.grasps);
      r.per_group[image.group].Add(score);
      r.per_image.push_back({image.group, image.name, image.id, score.iou});
      model_ms += timing.model_ms;
      total_ms += timing.total_ms;
      ++timed;
    }
    if (progress) progress(i + 1, total);
  }
  if (timed > 0) {
    r.model_ms_per_image = model_ms / timed;
    r.ms_per_image = total_ms / timed;
  }
  return r;
}

}  // namespace graspkit::nets
