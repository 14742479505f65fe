#pragma once
/// @file
/// The `bench train` harness: the time of one training step (forward, backward, SGD step) of the
/// detector on a fixed synthetic batch, for several variants (memory format, autocast) measured
/// round-robin in one process so that load on the machine hits them alike. No LibTorch here.

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "graspkit/core/stats.h"
#include "graspkit/nets/model_config.h"

namespace graspkit::nets {

/// The variants `bench train` knows, in their order: "baseline" (as TrainDetector trains),
/// "channels-last" (model and input in torch::MemoryFormat::ChannelsLast), "bf16" (CPU autocast
/// to bfloat16 around the forward pass; backward and the SGD step as usual).
const std::vector<std::string>& TrainBenchVariantNames();

/// Parses a comma-separated list of variant names ("baseline,bf16").
/// @throws std::invalid_argument naming the unknown or repeated name, or for an empty list.
std::vector<std::string> ParseTrainBenchVariants(const std::string& list);

/// How the training step is timed.
struct TrainBenchParams {
  int iterations = 10;     ///< Timed steps of each variant, after one untimed warm-up step. @pre ≥ 1.
  int batch = 4;           ///< Images per step. @pre ≥ 1.
  int threads = 2;         ///< Intra-op threads. @pre in [1, 256].
  std::uint64_t seed = 1;  ///< Initial weights and the synthetic images.
  std::vector<std::string> variants = TrainBenchVariantNames();  ///< @pre known names, no repeats.
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// One variant's times in milliseconds per step (wall clock).
struct TrainVariantResult {
  std::string name;
  bool ok = false;
  std::string error;             ///< What the variant threw, when !ok.
  SampleSummary step_ms;         ///< When ok.
  double ratio_to_baseline = 0;  ///< Median / baseline's median; 0 when either is missing.
};

struct TrainBenchResult {
  std::vector<TrainVariantResult> variants;
  std::string model;  ///< A short description of the architecture.
  int image_width = 640, image_height = 480, canvas_width = 0, canvas_height = 0;
  int iterations = 0, batch = 0, threads = 0;
  /// The CPU's bfloat16 support: "amx_bf16", "avx512_bf16" or "none (bf16 is emulated)".
  std::string cpu_bf16;
};

/// Builds one detector per variant from `model` (same seed, so the same weights), a seeded batch
/// of 640×480 images with a few grasps each letterboxed onto the canvas, runs one warm-up step of
/// every variant, then params.iterations rounds of one timed step of every variant in turn.
/// A variant that throws is reported as failed with the message; the others go on.
/// @throws std::invalid_argument for bad params or a bad model config.
TrainBenchResult BenchTrain(const ModelConfig& model, const TrainBenchParams& params = {});

/// `graspkit bench train --json`: model, image, canvas, batch, threads, iterations, cpu_bf16 and
/// variants: [{name, ok, error (null when ok), step_ms {median, mean, min} (null when failed),
/// ratio_to_baseline (null when unknown)}].
nlohmann::json BenchTrainJson(const TrainBenchResult& result);

/// The text report of `graspkit bench train` (median ms per step and the ratio per variant).
std::string FormatBenchTrainReport(const TrainBenchResult& result);

}  // namespace graspkit::nets
