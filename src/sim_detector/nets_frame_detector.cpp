#include "graspkit/sim_detector/nets_frame_detector.h"

#include "graspkit/sim_detector/frame_image.h"

namespace graspkit::sim {

double NetsFrameDetector::mean_ms_after_first() const {
  if (frame_ms->size() < 2) return frame_ms->empty() ? 0.0 : frame_ms->front();
  double sum = 0.0;
  for (size_t i = 1; i < frame_ms->size(); ++i) sum += (*frame_ms)[i];
  return sum / static_cast<double>(frame_ms->size() - 1);
}

NetsFrameDetector MakeNetsFrameDetector(const std::filesystem::path& model, const nets::DetectorOptions& options) {
  NetsFrameDetector d;
  std::shared_ptr<nets::GraspDetector> detector = nets::CreateGraspDetector(model, options);
  d.describe = detector->Describe();
  d.params.model = model;
  d.params.detect = [detector, ms = d.frame_ms](const RenderedFrame& frame) {
    nets::DetectionTiming timing;
    DetectorOutput out;
    out.stage1 = detector->DetectTimed(BgrImageOf(frame), &timing);
    ms->push_back(timing.total_ms);
    return out;
  };
  return d;
}

}  // namespace graspkit::sim
