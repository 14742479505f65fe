#include "graspkit/sim_detector/nets_frame_detector.h"

#include "graspkit/core/angles.h"
#include "graspkit/core/rotated_box.h"
#include "graspkit/sim_detector/frame_image.h"

namespace graspkit::sim {

double NetsFrameDetector::mean_ms_after_first() const {
  if (frame_ms->size() < 2) return frame_ms->empty() ? 0.0 : frame_ms->front();
  double sum = 0.0;
  for (size_t i = 1; i < frame_ms->size(); ++i) sum += (*frame_ms)[i];
  return sum / static_cast<double>(frame_ms->size() - 1);
}

std::vector<Grasp> FuseWithObjectBoxes(const std::vector<Grasp>& ranked, const std::vector<RotatedBox>& boxes,
                                       double tolerance_deg) {
  std::vector<Grasp> fused;
  fused.reserve(ranked.size());
  for (const Grasp& g : ranked) {
    // The best-scoring box around the grasp centre (boxes are ranked); eq 11 needs the centre
    // inside S, so a box elsewhere could never fuse.
    std::optional<RotatedBox> box;
    for (const RotatedBox& b : boxes) {
      if (b.Contains(g.x, g.y)) {
        box = b;
        break;
      }
    }
    const AngleFusion f = FuseAngles(RadToDeg(g.theta), g.x, g.y, box, tolerance_deg);
    fused.push_back(WithAngleDeg(g, f.theta_deg));
  }
  return fused;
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
    if (detector->HasObjectBoxes()) out.fused = FuseWithObjectBoxes(all.grasps, all.object_boxes, tolerance_deg);
    ms->push_back(timing.total_ms);
    return out;
  };
  return d;
}

}  // namespace graspkit::sim
