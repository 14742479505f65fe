#pragma once
/// @file
/// The detector as evaluation and detection run it: a checkpoint, then test-time augmentation,
/// then the zoomed second pass, built in one place (the commands, the fold runs and the reranker
/// fit all call it). No LibTorch here.

#include <filesystem>
#include <memory>
#include <string>

#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/test_time_augmentation.h"
#include "graspkit/nets/zoom.h"

namespace graspkit::nets {

/// How a checkpoint is run: device, threads and the inference overrides, the mirrored views, the zoom.
struct InferenceOptions {
  DetectorOptions detector;
  TtaMode tta = TtaMode::kNone;
  ZoomParams zoom;
};

/// WithZoom(WithTestTimeAugmentation(CreateGraspDetector(checkpoint, options.detector), ...)).
/// @throws what those throw.
std::unique_ptr<GraspDetector> CreateInferenceDetector(const std::filesystem::path& checkpoint,
                                                       const InferenceOptions& options);

/// The name a scored result records for the grasp `chooser` ("" = the top-1) under `options`: the
/// chooser's name (or "stage1" once any lever is added), then "+tta-MODE", "+zoom-" + ZoomName and
/// "+voteIOU" (%g) for each lever in use. Two results with different names were scored differently.
std::string ScoredVariantName(const std::string& chooser, const InferenceOptions& options);

}  // namespace graspkit::nets
