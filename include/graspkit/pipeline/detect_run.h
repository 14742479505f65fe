#pragma once
/// @file
/// `graspkit detect` as one call: the pipeline on one input under an inference setting (the
/// mirrored views and the zoom of graspkit/nets/inference_detector.h), the result optionally
/// drawn into a picture, and its report as text and JSON. Built with the nets layer.

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "graspkit/nets/inference_detector.h"
#include "graspkit/pipeline/grasp_pipeline.h"

namespace graspkit {

/// What RunDetection runs and draws.
struct DetectRunParams {
  PipelineParams pipeline;  ///< The model, variant, object source and thresholds.
  /// The detector the model is loaded into: device and threads, test-time augmentation, zoom.
  nets::InferenceOptions inference;
  bool accurate = false;  ///< Reported only: `inference` is nets::AccurateInference.
  int top = 5;            ///< Ranked grasps reported (and drawn with `draw_ranked`). @pre ≥ 1.
  /// If set, the objects and their grasps are drawn on the image and written here (an image name:
  /// vision/image_io.h CheckImageOutput is the caller's, before the run).
  std::filesystem::path drawn;
  bool draw_ranked = false;  ///< With `drawn`: the `top` ranked grasps too (DrawRankedGrasps).
};

struct DetectRunResult {
  PipelineResult result;
  std::string description;  ///< GraspPipeline::Describe().
};

/// Loads the model under `params.inference`, runs the pipeline on `input` and writes the drawing.
/// @throws as nets::CreateInferenceDetector, GraspPipeline and WriteImageAtomic.
DetectRunResult RunDetection(const PipelineInput& input, const DetectRunParams& params);

/// `detect --json`: PipelineResultToJson(result, top) with "image" (`image`), "model", "variant",
/// "inference" (nets::ScoredVariantName), "accurate", "tta", "zoom": {"mode"} and "output" (the
/// drawing, or null).
nlohmann::json DetectRunJson(const DetectRunResult& run, const DetectRunParams& params,
                             const std::string& image);

/// `detect`'s text: "DESCRIPTION, variant V", FormatPipelineResult, and "drawn to OUT" when drawn.
std::string FormatDetectRun(const DetectRunResult& run, const DetectRunParams& params);

}  // namespace graspkit
