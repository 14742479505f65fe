#pragma once
/// @file
/// The `bench detect` harness: a detector's time per image beside a plain ResNet-18 forward pass
/// measured in the same process with the same threads. No LibTorch here.

#include <filesystem>
#include <optional>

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

}  // namespace graspkit::nets
