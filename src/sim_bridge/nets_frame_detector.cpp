#include "graspkit/sim_bridge/nets_frame_detector.h"

#include <nlohmann/json.hpp>

#include "graspkit/core/text.h"
#include "graspkit/pipeline/grasp_pipeline.h"
#include "graspkit/sim_bridge/frame_image.h"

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
  d.params.has_stage2 = detector->HasObjectBoxes();
  const double tolerance_deg = 180.0 / detector->config().angle_bins;  // eq 11's T: the bin width
  d.params.detect = [detector, tolerance_deg, ms = d.frame_ms](const RenderedFrame& frame) {
    nets::DetectionTiming timing;
    DetectorOutput out;
    const nets::DetectionOutput all = detector->DetectAll(BgrImageOf(frame), &timing);
    out.stage1 = all.grasps;
    // The object under each grasp is the renderer's instance (the segmentation branch's stand-in,
    // as for the pick); its box and eq 11 are the pipeline's.
    if (detector->HasObjectBoxes()) out.fused = FuseRankedGrasps(all, LabelImageOf(frame), tolerance_deg);
    ms->push_back(timing.total_ms);
    return out;
  };
  return d;
}

nlohmann::json NetsFrameDetectorJson(const NetsFrameDetector& d) {
  return {{"model", d.params.model.string()}, {"pick", ToString(d.params.pick)},
          {"describe", d.describe},           {"detections", d.calls()},
          {"first_ms", d.frame_ms->front()},  {"mean_ms", d.mean_ms_after_first()}};
}

std::string FormatNetsFrameDetector(const NetsFrameDetector& d) {
  std::string out;
  Appendf(&out, "detector: %s, %.1f ms a frame after the first (%.0f ms) over %d frames\n", d.describe.c_str(),
          d.mean_ms_after_first(), d.frame_ms->front(), d.calls());
  return out;
}

}  // namespace graspkit::sim
