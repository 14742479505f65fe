#include "graspkit/nets/bench_detect.h"

#include <chrono>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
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
  r.detector = detector.Describe();
  r.image_width = image.cols;
  r.image_height = image.rows;
  r.canvas_width = detector.config().input_width;
  r.canvas_height = detector.config().input_height;
  r.iterations = params.iterations;
  r.threads = options.threads;
  r.device = options.device;
  return r;
}

cv::Mat DefaultBenchImage() {
  cv::Mat image(480, 640, CV_8UC3);
  cv::theRNG().state = 12345;
  cv::randu(image, 0, 255);
  return image;
}

namespace {
nlohmann::json Figures(const SampleSummary& s) { return {{"median", s.median}, {"mean", s.mean}, {"min", s.min}}; }
std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }
}  // namespace

nlohmann::json BenchDetectJson(const DetectBenchResult& r, const std::filesystem::path& model) {
  return {{"model", model.string()},
          {"detector", r.detector},
          {"image", SizeText(r.image_width, r.image_height)},
          {"canvas", SizeText(r.canvas_width, r.canvas_height)},
          {"threads", r.threads},
          {"device", r.device},
          {"iterations", r.iterations},
          {"detect_ms", Figures(r.detect_ms)},
          {"model_ms", Figures(r.model_ms)},
          {"decode_ms", r.decode_ms ? nlohmann::json(*r.decode_ms) : nlohmann::json(nullptr)},
          {"resnet18_224_ms", r.resnet18_224_ms},
          {"resnet18_full_ms", r.resnet18_full_ms},
          {"ratio_to_resnet18_224", r.RatioTo224()},
          {"ratio_to_resnet18_full", r.RatioToFull()}};
}

std::string FormatBenchDetectReport(const DetectBenchResult& r) {
  const std::string size = SizeText(r.image_width, r.image_height);
  std::string out;
  Appendf(&out, "%s\nimage %s, %d threads, %d runs (medians)\n", r.detector.c_str(), size.c_str(), r.threads,
          r.iterations);
  Appendf(&out, "%-34s %9.1f ms\n", "detect, end to end", r.detect_ms.median);
  Appendf(&out, "%-34s %9.1f ms\n", "  of which the network", r.model_ms.median);
  if (r.decode_ms) Appendf(&out, "%-34s %9.1f ms\n", "decoding the image file (not above)", *r.decode_ms);
  Appendf(&out, "%-34s %9.1f ms   (detect / this = %.2f)\n", "ResNet-18 forward, 224x224", r.resnet18_224_ms,
          r.RatioTo224());
  Appendf(&out, "%-34s %9.1f ms   (detect / this = %.2f)\n", ("ResNet-18 forward, " + size).c_str(),
          r.resnet18_full_ms, r.RatioToFull());
  return out;
}

}  // namespace graspkit::nets
