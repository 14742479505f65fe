#include "graspkit/pipeline/detect_run.h"

#include <nlohmann/json.hpp>

#include "graspkit/pipeline/object_report.h"
#include "graspkit/vision/image_io.h"

namespace graspkit {

DetectRunResult RunDetection(const PipelineInput& input, const DetectRunParams& params) {
  GraspPipeline pipeline(nets::CreateInferenceDetector(params.pipeline.model, params.inference),
                         params.pipeline);
  DetectRunResult run;
  run.result = pipeline.Run(input);
  run.description = pipeline.Describe();
  if (!params.drawn.empty()) {
    cv::Mat canvas = input.bgr.clone();
    if (params.draw_ranked) DrawRankedGrasps(canvas, run.result, params.top);
    DrawPipelineResult(canvas, run.result);
    WriteImageAtomic(params.drawn, canvas);
  }
  return run;
}

nlohmann::json DetectRunJson(const DetectRunResult& run, const DetectRunParams& params,
                             const std::string& image) {
  const std::string variant = ToString(params.pipeline.variant);
  nlohmann::json j = PipelineResultToJson(run.result, params.top);
  j["image"] = image;
  j["model"] = params.pipeline.model.string();
  j["variant"] = variant;
  j["inference"] = nets::ScoredVariantName(variant, params.inference);
  j["accurate"] = params.accurate;
  j["tta"] = nets::ToString(params.inference.tta);
  j["zoom"] = {{"mode", nets::ToString(params.inference.zoom.mode)}};
  j["output"] = params.drawn.empty() ? nlohmann::json(nullptr) : nlohmann::json(params.drawn.string());
  return j;
}

std::string FormatDetectRun(const DetectRunResult& run, const DetectRunParams& params) {
  std::string out = run.description + ", variant " + ToString(params.pipeline.variant) + "\n" +
                    FormatPipelineResult(run.result, params.top);
  if (!params.drawn.empty()) out += "drawn to " + params.drawn.string() + "\n";
  return out;
}

}  // namespace graspkit
