#include "graspkit/pipeline/image_demo.h"

#include <nlohmann/json.hpp>

#include "graspkit/core/text.h"
#include "graspkit/pipeline/object_report.h"
#include "graspkit/vision/image_io.h"

namespace graspkit {

ImageDemoResult RunImageDemo(const PipelineInput& input, const PipelineParams& params,
                             const std::filesystem::path& out_dir) {
  GraspPipeline pipeline(params);
  ImageDemoResult demo;
  demo.result = pipeline.Run(input);
  demo.model = pipeline.model();
  demo.description = pipeline.Describe();
  cv::Mat canvas = input.bgr.clone();
  DrawPipelineResult(canvas, demo.result);
  demo.drawn = out_dir / "grasps.png";
  WriteImageAtomic(demo.drawn, canvas);
  return demo;
}

nlohmann::json ImageDemoJson(const ImageDemoResult& demo, const std::string& image) {
  nlohmann::json objects = nlohmann::json::array();
  for (const ObjectGrasp& obj : demo.result.objects) objects.push_back(ObjectGraspToJson(obj));
  return {{"model", demo.model.string()}, {"image", image},  {"objects", objects}, {"executed", nullptr},
          {"files", {demo.drawn.string()}}, {"ms", demo.result.total_ms}};
}

std::string FormatImageDemo(const ImageDemoResult& demo, const std::string& image) {
  std::string out;
  Appendf(&out, "graspkit demo: %s on %s (%.0f ms)\n", demo.description.c_str(), image.c_str(), demo.result.total_ms);
  for (const ObjectGrasp& obj : demo.result.objects) out += FormatObjectGrasp(obj);
  Appendf(&out, "wrote %s\n", demo.drawn.string().c_str());
  return out;
}

}  // namespace graspkit
