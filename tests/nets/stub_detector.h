#pragma once
// A GraspDetector test double for the nets suites: a fixed ranked list per image, keyed by the
// image's width (each test image gets its own), and a count of the calls.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "graspkit/nets/grasp_detector.h"

namespace graspkit::test {

class StubDetector : public nets::GraspDetector {
 public:
  explicit StubDetector(std::map<int, std::vector<Grasp>> by_width) : by_width_(std::move(by_width)) {}
  std::vector<Grasp> DetectTimed(const cv::Mat& bgr, nets::DetectionTiming* timing) override {
    if (timing) *timing = {1.0, 1.0};
    ++calls;
    return by_width_.at(bgr.cols);
  }
  std::string Describe() const override { return "stub"; }
  const nets::ModelConfig& config() const override { return config_; }
  int calls = 0;  ///< DetectTimed calls so far.

 private:
  std::map<int, std::vector<Grasp>> by_width_;
  nets::ModelConfig config_;
};

}  // namespace graspkit::test
