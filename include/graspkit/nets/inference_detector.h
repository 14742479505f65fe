#pragma once
/// @file
/// The detector as evaluation and detection run it: a checkpoint, then test-time augmentation,
/// then the zoomed second pass, built in one place (the commands and the fold runs call it). No LibTorch here.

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

/// The measured best inference setting (`--accurate`): the four mirrored views (TtaMode::kFlips)
/// pooled with the zoomed second pass (ZoomMode::kPool), on `detector`'s device and threads.
/// Measured on Cornell, five folds, 655 held-out images, J > 0.25 (docs/detector.md): 89.5 %
/// against one pass's 85.3 % image-wise (+4.1 ± 1.3 points), 88.4 % against 85.6 % object-wise
/// (+2.7 ± 1.1); about 8 times one pass's time on a 640×480 frame (299 against 38 ms median, 2
/// threads). A 224×224 crop pays no zoom.
InferenceOptions AccurateInference(const DetectorOptions& detector = {});

/// WithZoom(WithTestTimeAugmentation(CreateGraspDetector(checkpoint, options.detector), ...)).
/// @throws what those throw.
std::unique_ptr<GraspDetector> CreateInferenceDetector(const std::filesystem::path& checkpoint,
                                                       const InferenceOptions& options);

/// The name a scored result records for the grasp `chooser` ("" = the top-1) under `options`: the
/// chooser's name (or "stage1" once any lever is added), then "+tta-MODE" and "+zoom-" + ZoomName
/// (zoom.h) for each lever in use. Two results with different names were scored differently.
std::string ScoredVariantName(const std::string& chooser, const InferenceOptions& options);

}  // namespace graspkit::nets
