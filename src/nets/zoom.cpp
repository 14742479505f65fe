#include "graspkit/nets/zoom.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "graspkit/core/error.h"
#include "graspkit/core/top_k.h"
#include "graspkit/nets/letterbox.h"
#include "graspkit/nets/test_time_augmentation.h"

namespace graspkit::nets {

ZoomMode ParseZoomMode(const std::string& name) {
  if (name == "none") return ZoomMode::kNone;
  if (name == "replace") return ZoomMode::kReplace;
  if (name == "pool") return ZoomMode::kPool;
  throw std::invalid_argument("zoom \"" + name + "\": expected none, replace or pool");
}

std::string ToString(ZoomMode mode) {
  switch (mode) {
    case ZoomMode::kNone:
      return "none";
    case ZoomMode::kReplace:
      return "replace";
    case ZoomMode::kPool:
      return "pool";
  }
  return "none";
}

void ZoomParams::Validate() const {
  GRASPKIT_CHECK_ARG(window >= 32, "zoom window must be >= 32 px, got ", window);
  GRASPKIT_CHECK_ARG(std::isfinite(min_gain) && min_gain >= 1, "zoom min_gain must be >= 1, got ", min_gain);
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

std::vector<Grasp> CombineZoomedGrasps(const std::vector<Grasp>& whole, const std::vector<Grasp>& window, ZoomMode mode,
                                       int max_count) {
  GRASPKIT_CHECK_ARG(mode != ZoomMode::kNone, "CombineZoomedGrasps needs replace or pool");
  if (mode == ZoomMode::kPool) return PoolAugmentedGrasps({whole, window}, max_count);
  // The whole image's scores are scaled (order kept) to lie below the window's lowest, so that a
  // chooser that picks by score, as the stage-2 variants do, sees the window's grasps first too.
  double window_min = std::numeric_limits<double>::infinity(), whole_max = 0;
  for (const Grasp& g : window) window_min = std::min(window_min, g.score);
  for (const Grasp& g : whole) whole_max = std::max(whole_max, g.score);
  const double factor = !window.empty() && whole_max >= window_min ? std::max(window_min, 0.0) / whole_max * 0.5 : 1.0;
  std::vector<Grasp> out;
  auto add = [&](const Grasp& g) {
    if (max_count > 0 && static_cast<int>(out.size()) >= max_count) return;
    if (std::none_of(out.begin(), out.end(), [&g](const Grasp& k) { return IsNearDuplicate(g, k); })) out.push_back(g);
  };
  for (const Grasp& g : window) add(g);
  for (Grasp g : whole) {
    g.score *= factor;
    add(g);
  }
  return out;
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
    const cv::Rect window = ZoomWindow(best.x, best.y, bgr.size(), params_.window);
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
    out.grasps = CombineZoomedGrasps(out.grasps, back, params_.mode, config().detections_per_image);
    if (timing) {
      timing->model_ms += second.model_ms;
      timing->total_ms += second.total_ms;
    }
    return out;
  }

  bool HasSegmentation() const override { return inner_->HasSegmentation(); }
  bool HasObjectBoxes() const override { return inner_->HasObjectBoxes(); }
  std::string Describe() const override {
    return inner_->Describe() + ", zoom " + ToString(params_.mode) + " (" + std::to_string(params_.window) + " px)";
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
