#include "graspkit/nets/zoom.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "graspkit/core/error.h"
#include "graspkit/nets/letterbox.h"
#include "graspkit/nets/test_time_augmentation.h"

namespace graspkit::nets {

ZoomMode ParseZoomMode(const std::string& name) {
  if (name == "none") return ZoomMode::kNone;
  if (name == "pool") return ZoomMode::kPool;
  throw std::invalid_argument("zoom \"" + name + "\": expected none or pool");
}

std::string ToString(ZoomMode mode) { return mode == ZoomMode::kPool ? "pool" : "none"; }

void ZoomParams::Validate() const {
  GRASPKIT_CHECK_ARG(std::isfinite(window_per_object) && window_per_object > 0,
                     "zoom window_per_object must be > 0, got ", window_per_object);
  GRASPKIT_CHECK_ARG(std::isfinite(max_magnification) && max_magnification > 0,
                     "zoom max_magnification must be > 0, got ", max_magnification);
  GRASPKIT_CHECK_ARG(std::isfinite(min_gain) && min_gain >= 1, "zoom min_gain must be >= 1, got ", min_gain);
}

std::string ZoomName(const ZoomParams& params) {
  if (params.mode == ZoomMode::kNone) return "none";
  char name[64];
  std::snprintf(name, sizeof name, "pool-obj%g", params.window_per_object);
  std::string out = name;
  if (params.min_gain != ZoomParams{}.min_gain) {
    std::snprintf(name, sizeof name, "-g%g", params.min_gain);
    out += name;
  }
  return out;
}

int ZoomWindowSide(const Grasp& best, const std::vector<RotatedBox>& boxes, cv::Size canvas, const ZoomParams& params) {
  // The side at which the window reaches the canvas at max_magnification (a square's letterbox
  // scale is the canvas's short side over the square's).
  const double floor_side = std::min(canvas.width, canvas.height) / params.max_magnification;
  double side = floor_side;
  const RotatedBox* nearest = nullptr;
  double nearest_d2 = std::numeric_limits<double>::infinity();
  for (const RotatedBox& b : boxes) {
    if (!b.IsFinite()) continue;
    const double d2 = (b.x - best.x) * (b.x - best.x) + (b.y - best.y) * (b.y - best.y);
    if (d2 < nearest_d2) {
      nearest_d2 = d2;
      nearest = &b;
    }
  }
  // Capped before the cast: a wild box must not overflow the int.
  if (nearest) side = std::max(side, std::min(params.window_per_object * std::max(nearest->w, nearest->h), 1e7));
  return static_cast<int>(std::lround(side));
}

cv::Rect ZoomWindow(double x, double y, cv::Size size, int window) {
  const int w = std::min(window, size.width), h = std::min(window, size.height);
  // Clamped before rounding: a far-off (or non-finite: the centre) point must not overflow lround.
  const double cx = std::isfinite(x) ? std::clamp(x, 0.0, static_cast<double>(size.width)) : size.width / 2.0;
  const double cy = std::isfinite(y) ? std::clamp(y, 0.0, static_cast<double>(size.height)) : size.height / 2.0;
  const int x0 = std::clamp(static_cast<int>(std::lround(cx - w / 2.0)), 0, size.width - w);
  const int y0 = std::clamp(static_cast<int>(std::lround(cy - h / 2.0)), 0, size.height - h);
  return {x0, y0, w, h};
}

std::vector<Grasp> CombineZoomedGrasps(const std::vector<Grasp>& whole, const std::vector<Grasp>& window,
                                       int max_count) {
  return PoolAugmentedGrasps({whole, window}, max_count);
}

namespace {

class ZoomDetector final : public GraspDetector {
 public:
  ZoomDetector(std::unique_ptr<GraspDetector> inner, ZoomParams params) : inner_(std::move(inner)), params_(params) {}

  std::vector<Grasp> DetectTimed(const cv::Mat& bgr, DetectionTiming* timing) override {
    return DetectAll(bgr, timing).grasps;
  }

  DetectionOutput DetectAll(const cv::Mat& bgr, DetectionTiming* timing) override {
    GRASPKIT_CHECK_ARG(!bgr.empty() && bgr.type() == CV_8UC3, "detect: expected a non-empty 8-bit BGR image, got ",
                       bgr.rows, "x", bgr.cols, " of OpenCV type ", bgr.type());
    DetectionTiming first;
    DetectionOutput out = inner_->DetectAll(bgr, &first);
    if (timing) *timing = first;
    if (out.grasps.empty()) return out;
    const cv::Size canvas(config().input_width, config().input_height);
    const Grasp& best = out.grasps.front();
    const int side = ZoomWindowSide(best, out.object_boxes, canvas, params_);
    const cv::Rect window = ZoomWindow(best.x, best.y, bgr.size(), side);
    const double gain = FitLetterbox(window.size(), canvas).scale / FitLetterbox(bgr.size(), canvas).scale;
    if (gain < params_.min_gain) return out;
    DetectionTiming second;
    // A copy, not a view: the inner detector may keep or change what it is given.
    const DetectionOutput zoomed = inner_->DetectAll(bgr(window).clone(), &second);
    std::vector<Grasp> back = zoomed.grasps;
    for (Grasp& g : back) {
      g.x += window.x;
      g.y += window.y;
    }
    out.grasps = CombineZoomedGrasps(out.grasps, back, config().detections_per_image);
    if (timing) {
      timing->model_ms += second.model_ms;
      timing->total_ms += second.total_ms;
    }
    return out;
  }

  bool HasSegmentation() const override { return inner_->HasSegmentation(); }
  bool HasObjectBoxes() const override { return inner_->HasObjectBoxes(); }
  std::string Describe() const override {
    return inner_->Describe() + ", zoom " + ZoomName(params_);
  }
  const ModelConfig& config() const override { return inner_->config(); }

 private:
  std::unique_ptr<GraspDetector> inner_;
  ZoomParams params_;
};

}  // namespace

std::unique_ptr<GraspDetector> WithZoom(std::unique_ptr<GraspDetector> detector, const ZoomParams& params) {
  GRASPKIT_CHECK_ARG(detector != nullptr, "zoom needs a detector");
  params.Validate();
  if (params.mode == ZoomMode::kNone) return detector;
  return std::make_unique<ZoomDetector>(std::move(detector), params);
}

}  // namespace graspkit::nets
