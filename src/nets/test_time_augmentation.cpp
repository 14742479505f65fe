#include "graspkit/nets/test_time_augmentation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <utility>

#include <opencv2/core.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rotated_iou.h"
#include "graspkit/core/top_k.h"

namespace graspkit::nets {

TtaMode ParseTtaMode(const std::string& name) {
  if (name == "none") return TtaMode::kNone;
  if (name == "flips") return TtaMode::kFlips;
  throw std::invalid_argument("test-time augmentation \"" + name + "\": expected none or flips");
}

std::string ToString(TtaMode mode) {
  return mode == TtaMode::kFlips ? "flips" : "none";
}

void TtaPoolParams::Validate() const {
  GRASPKIT_CHECK_ARG(min_iou >= 0 && min_iou < 1, "tta min_iou must be in [0, 1), got ", min_iou);
  GRASPKIT_CHECK_ARG(max_angle_deg > 0 && max_angle_deg <= 90, "tta max_angle_deg must be in (0, 90], got ",
                     max_angle_deg);
}

Grasp MirrorGrasp(const Grasp& g, bool left_right, bool up_down, int cols, int rows) {
  Grasp out = g;
  if (left_right) out.x = cols - 1 - g.x;
  if (up_down) out.y = rows - 1 - g.y;
  if (left_right != up_down) out.theta = WrapHalfPi(-g.theta);
  return out;
}


namespace {

bool SameGrasp(const Grasp& a, const Grasp& b, const TtaPoolParams& p) {
  if (!a.IsFinite() || !b.IsFinite()) return false;
  if (RadToDeg(GraspAngleDistance(a.theta, b.theta)) > p.max_angle_deg) return false;
  const double reach = 0.5 * (std::hypot(a.w, a.h) + std::hypot(b.w, b.h));
  if (std::abs(a.x - b.x) > reach || std::abs(a.y - b.y) > reach) return false;
  return RotatedIoU(a, b) > p.min_iou;
}

}  // namespace

std::vector<Grasp> PoolAugmentedGrasps(const std::vector<std::vector<Grasp>>& views, int max_count,
                                       const TtaPoolParams& params) {
  params.Validate();
  GRASPKIT_CHECK_ARG(!views.empty(), "test-time augmentation needs at least one view");
  GRASPKIT_CHECK_ARG(max_count >= 0, "max_count must be >= 0, got ", max_count);
  const double nviews = static_cast<double>(views.size());
  std::vector<Grasp> pooled;
  for (size_t v = 0; v < views.size(); ++v) {
    for (const Grasp& c : views[v]) {
      if (!c.IsFinite()) continue;
      double score = 0, wsum = 0, x = 0, y = 0, w = 0, h = 0, cs = 0, sn = 0;
      for (size_t u = 0; u < views.size(); ++u) {
        const Grasp* best = nullptr;
        if (u == v) {
          best = &c;
        } else {
          for (const Grasp& g : views[u]) {
            if ((!best || g.score > best->score) && SameGrasp(c, g, params)) best = &g;
          }
        }
        if (!best) continue;
        const double s = std::max(best->score, 0.0);
        score += s;
        wsum += s;
        x += s * best->x;
        y += s * best->y;
        w += s * best->w;
        h += s * best->h;
        cs += s * std::cos(2 * best->theta);
        sn += s * std::sin(2 * best->theta);
      }
      Grasp p = c;
      if (wsum > 0) {
        p.x = x / wsum;
        p.y = y / wsum;
        p.w = w / wsum;
        p.h = h / wsum;
        p.theta = (cs == 0 && sn == 0) ? c.theta : WrapHalfPi(0.5 * std::atan2(sn, cs));
      }
      p.score = score / nviews;
      pooled.push_back(p);
    }
  }
  std::stable_sort(pooled.begin(), pooled.end(), [](const Grasp& a, const Grasp& b) { return a.score > b.score; });
  std::vector<Grasp> kept;
  for (const Grasp& c : pooled) {
    if (max_count > 0 && static_cast<int>(kept.size()) >= max_count) break;
    const bool repeats = std::any_of(kept.begin(), kept.end(), [&c](const Grasp& k) { return IsNearDuplicate(c, k); });
    if (!repeats) kept.push_back(c);
  }
  return kept;
}

namespace {

class AugmentedDetector final : public GraspDetector {
 public:
  AugmentedDetector(std::unique_ptr<GraspDetector> inner, TtaMode mode, TtaPoolParams params)
      : inner_(std::move(inner)), mode_(mode), params_(params) {}

  std::vector<Grasp> DetectTimed(const cv::Mat& bgr, DetectionTiming* timing) override {
    return DetectAll(bgr, timing).grasps;
  }

  DetectionOutput DetectAll(const cv::Mat& bgr, DetectionTiming* timing) override {
    GRASPKIT_CHECK_ARG(!bgr.empty() && bgr.type() == CV_8UC3, "detect: expected a non-empty 8-bit BGR image, got ",
                       bgr.rows, "x", bgr.cols, " of OpenCV type ", bgr.type());
    // (left-right, up-down) of each view; the first is the input.
    const std::vector<std::pair<bool, bool>> mirrors = {{false, false}, {true, false}, {false, true}, {true, true}};
    DetectionOutput out;
    std::vector<std::vector<Grasp>> views;
    cv::Mat probability_sum;
    int probabilities = 0;
    DetectionTiming total;
    for (const auto& [lr, ud] : mirrors) {
      // cv::flip into a fresh Mat: flipping into a header that shares `bgr`'s pixels would mirror
      // the caller's image in place (and every later view with it).
      cv::Mat view;
      if (lr || ud) {
        cv::flip(bgr, view, lr && ud ? -1 : (lr ? 1 : 0));
      } else {
        view = bgr;
      }
      DetectionTiming t;
      DetectionOutput d = inner_->DetectAll(view, &t);
      total.model_ms += t.model_ms;
      total.total_ms += t.total_ms;
      std::vector<Grasp> back;
      for (const Grasp& g : d.grasps) back.push_back(MirrorGrasp(g, lr, ud, bgr.cols, bgr.rows));
      views.push_back(std::move(back));
      if (!d.object_probability.empty()) {
        cv::Mat p;  // fresh, as `view`: the inner detector's mask may share its pixels with a cache
        if (lr || ud) {
          cv::flip(d.object_probability, p, lr && ud ? -1 : (lr ? 1 : 0));
        } else {
          p = d.object_probability;
        }
        if (probability_sum.empty()) {
          probability_sum = p.clone();
        } else {
          probability_sum += p;
        }
        ++probabilities;
      }
      if (!lr && !ud) out.object_boxes = std::move(d.object_boxes);
    }
    out.grasps = PoolAugmentedGrasps(views, inner_->config().detections_per_image, params_);
    if (probabilities > 0) out.object_probability = probability_sum / probabilities;
    if (timing) *timing = total;
    return out;
  }

  bool HasSegmentation() const override { return inner_->HasSegmentation(); }
  bool HasObjectBoxes() const override { return inner_->HasObjectBoxes(); }
  std::string Describe() const override { return inner_->Describe() + ", test-time augmentation " + ToString(mode_); }
  const ModelConfig& config() const override { return inner_->config(); }

 private:
  std::unique_ptr<GraspDetector> inner_;
  TtaMode mode_;
  TtaPoolParams params_;
};

}  // namespace

std::unique_ptr<GraspDetector> WithTestTimeAugmentation(std::unique_ptr<GraspDetector> detector, TtaMode mode,
                                                        const TtaPoolParams& params) {
  GRASPKIT_CHECK_ARG(detector != nullptr, "test-time augmentation needs a detector");
  params.Validate();
  if (mode == TtaMode::kNone) return detector;
  return std::make_unique<AugmentedDetector>(std::move(detector), mode, params);
}

}  // namespace graspkit::nets
