#pragma once
/// @file
/// The `bench detect` harness: a detector's time per image beside a plain ResNet-18 forward pass
/// measured in the same process with the same threads. No LibTorch here.

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include <opencv2/core.hpp>

#include "graspkit/core/stats.h"
#include "graspkit/nets/grasp_detector.h"

namespace graspkit::nets {

/// How the detector is timed.
struct DetectBenchParams {
  int warmup = 2;       ///< Untimed runs first (kernels built, caches warm). @pre ≥ 0.
  int iterations = 20;  ///< Timed runs of each measurement. @pre ≥ 1.
  /// When set, decoding this image file (data/cornell.h ReadRgbImage) is timed too: Detect()
  /// starts from decoded pixels, so it is reported beside, not inside, the detection time.
  std::optional<std::filesystem::path> image_file;
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// Times in milliseconds (wall clock).
struct DetectBenchResult {
  SampleSummary detect_ms;             ///< DetectionTiming::total_ms per run (BGR image → grasps).
  SampleSummary model_ms;              ///< DetectionTiming::model_ms per run (the network alone).
  std::optional<double> decode_ms;     ///< Median decode time of `image_file`, when given.
  double resnet18_224_ms = 0;          ///< ReferenceResNet18ForwardMs at 224×224.
  double resnet18_full_ms = 0;         ///< ReferenceResNet18ForwardMs at the image's size.
  // What was timed, for the reports.
  std::string detector;      ///< GraspDetector::Describe().
  int image_width = 0, image_height = 0, canvas_width = 0, canvas_height = 0;
  int iterations = 0, threads = 0;
  std::string device;
  double RatioTo224() const { return detect_ms.median / resnet18_224_ms; }   ///< Median detect / reference.
  double RatioToFull() const { return detect_ms.median / resnet18_full_ms; } ///< Median detect / reference.
};

/// Runs `detector` on `image` params.warmup times untimed, then params.iterations times timed,
/// then (if set) decodes params.image_file as often, then times the ResNet-18 reference with
/// `options` (its device and threads should be the detector's).
/// @throws std::invalid_argument for bad params or an empty image; DataError when image_file
///   cannot be decoded; what the detector throws.
DetectBenchResult BenchDetect(GraspDetector& detector, const cv::Mat& image, const DetectorOptions& options,
                              const DetectBenchParams& params = {});

/// A seeded random 640×480 BGR image: the default input of `graspkit bench detect`.
cv::Mat DefaultBenchImage();

/// `graspkit bench detect --json`: model (the checkpoint path given), detector, image, canvas,
/// threads, device, iterations, detect_ms and model_ms ({median, mean, min}), decode_ms (null
/// without an image file), resnet18_224_ms, resnet18_full_ms and the two ratios.
nlohmann::json BenchDetectJson(const DetectBenchResult& result, const std::filesystem::path& model);

/// The text report of `graspkit bench detect` (medians, the two ratios).
std::string FormatBenchDetectReport(const DetectBenchResult& result);

}  // namespace graspkit::nets
