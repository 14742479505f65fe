#include "graspkit/nets/bench_detect.h"

#include <chrono>
#include <vector>

#include "graspkit/core/error.h"
#include "graspkit/data/cornell.h"

namespace graspkit::nets {

void DetectBenchParams::Validate() const {
  GRASPKIT_CHECK_ARG(warmup >= 0, "warm-up runs must be >= 0, got ", warmup);
  GRASPKIT_CHECK_ARG(iterations >= 1, "timed iterations must be >= 1, got ", iterations);
}

DetectBenchResult BenchDetect(GraspDetector& detector, const cv::Mat& image, const DetectorOptions& options,
                              const DetectBenchParams& params) {
  params.Validate();
  GRASPKIT_CHECK_ARG(!image.empty(), "bench detect needs an image, got an empty one");
  for (int i = 0; i < params.warmup; ++i) detector.Detect(image);
  std::vector<double> total, net;
  for (int i = 0; i < params.iterations; ++i) {
    DetectionTiming t;
    detector.DetectTimed(image, &t);
    total.push_back(t.total_ms);
    net.push_back(t.model_ms);
  }
  DetectBenchResult r;
  r.detect_ms = Summarize(total);
  r.model_ms = Summarize(net);
  if (params.image_file) {
    std::vector<double> decode;
    for (int i = 0; i < params.iterations; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      ReadRgbImage(*params.image_file);
      decode.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    r.decode_ms = Median(decode);
  }
  r.resnet18_224_ms = ReferenceResNet18ForwardMs(224, 224, params.iterations, options);
  r.resnet18_full_ms = ReferenceResNet18ForwardMs(image.rows, image.cols, params.iterations, options);
  return r;
}

}  // namespace graspkit::nets
