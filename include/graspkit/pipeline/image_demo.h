#pragma once
/// @file
/// `graspkit demo --rgb`: the pipeline on the user's own image (detection → base frame → joints,
/// no simulation), its objects and grasps drawn into a folder, and the report.

#include <filesystem>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/pipeline/grasp_pipeline.h"

namespace graspkit {

struct ImageDemoResult {
  PipelineResult result;
  std::filesystem::path model;      ///< The checkpoint that ran.
  std::string description;          ///< GraspPipeline::Describe().
  std::filesystem::path drawn;      ///< OUT_DIR/grasps.png: DrawPipelineResult on the image.
};

/// Runs GraspPipeline(params) on `input` and writes OUT_DIR/grasps.png (atomically).
/// @pre `out_dir` exists (the caller prepares it). @throws as GraspPipeline and WriteImageAtomic.
ImageDemoResult RunImageDemo(const PipelineInput& input, const PipelineParams& params,
                             const std::filesystem::path& out_dir);

/// `demo --rgb --json`: {"model", "image" (`image`), "objects" (ObjectGraspToJson each),
/// "executed": null, "files": [grasps.png], "ms"}.
nlohmann::json ImageDemoJson(const ImageDemoResult& demo, const std::string& image);

/// `demo --rgb`'s text: "graspkit demo: DESCRIPTION on IMAGE (N ms)", FormatObjectGrasp of each
/// object, "wrote OUT_DIR/grasps.png".
std::string FormatImageDemo(const ImageDemoResult& demo, const std::string& image);

}  // namespace graspkit
