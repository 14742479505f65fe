#pragma once
/// @file
/// The `bench train` harness: the time of one training step (forward, backward, SGD step) of the
/// detector on a fixed synthetic batch. (Its channels-last and bf16 variants were not kept:
/// docs/experiments/not-kept.md.) No LibTorch here.

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "graspkit/core/stats.h"
#include "graspkit/nets/model_config.h"

namespace graspkit::nets {

/// How the training step is timed.
struct TrainBenchParams {
  int iterations = 10;     ///< Timed steps, after one untimed warm-up step. @pre ≥ 1.
  int batch = 4;           ///< Images per step. @pre ≥ 1.
  int threads = 2;         ///< Intra-op threads. @pre in [1, 256].
  std::uint64_t seed = 1;  ///< Initial weights and the synthetic images.
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// The step's times in milliseconds (wall clock).
struct TrainBenchResult {
  SampleSummary step_ms;
  std::string model;  ///< A short description of the architecture.
  int image_width = 640, image_height = 480, canvas_width = 0, canvas_height = 0;
  int iterations = 0, batch = 0, threads = 0;
};

/// Builds a detector from `model` (seeded weights), a seeded batch of 640×480 images with a few
/// grasps each letterboxed onto the canvas, runs one warm-up step, then params.iterations timed steps.
/// @throws std::invalid_argument for bad params or a bad model config.
TrainBenchResult BenchTrain(const ModelConfig& model, const TrainBenchParams& params = {});

/// `bench train --json`: model, image, canvas, batch, threads, iterations and step_ms {median, mean, min}.
nlohmann::json BenchTrainJson(const TrainBenchResult& result);

/// The text report of `bench train` (median and min ms per step).
std::string FormatBenchTrainReport(const TrainBenchResult& result);

}  // namespace graspkit::nets
