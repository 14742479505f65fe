#pragma once
/// @file
/// The seam between grasp detection and its users (GPD's `Classifier::create` habit): an interface
/// that takes an image and returns ranked grasps, one implementation per backend. The simulation
/// and the command line hold a `GraspDetector`; only the factory knows it is a LibTorch
/// Faster R-CNN. No LibTorch in this header.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/core/grasp.h"
#include "graspkit/core/rotated_box.h"
#include "graspkit/nets/model_config.h"

namespace graspkit::nets {

/// Where the time of one detection went.
struct DetectionTiming {
  double model_ms = 0.0;  ///< The network (backbone → head, with proposal and final NMS).
  double total_ms = 0.0;  ///< Everything from the BGR image to grasps in its pixels.
};

/// Everything one forward pass gives: stage 1's ranked grasps and, where the model has them, the
/// stage-2 outputs (SPEC §3-§4), all in the pixels of the input image.
struct DetectionOutput {
  std::vector<Grasp> grasps;  ///< Ranked, best first (what Detect returns).
  /// The segmentation branch (ASPP, §2.3): per-pixel probability that the pixel belongs to an
  /// object, CV_32FC1 in [0, 1], the size of the input image. Empty when the model has no branch.
  cv::Mat object_probability;
  /// The R-CenterNet head (§2.4): rotated object boxes ranked by score (the centre heatmap's
  /// peak). Empty when the model has no head.
  std::vector<RotatedBox> object_boxes;
};

class GraspDetector {
 public:
  virtual ~GraspDetector() = default;
  /// Ranked grasps, best first, in the pixels of `bgr` (8-bit BGR, any size); `score` is the
  /// detector's confidence.
  /// @throws std::invalid_argument when the image is empty or not CV_8UC3.
  std::vector<Grasp> Detect(const cv::Mat& bgr) { return DetectTimed(bgr, nullptr); }
  /// As Detect, and fills `timing` when it is not null.
  virtual std::vector<Grasp> DetectTimed(const cv::Mat& bgr, DetectionTiming* timing) = 0;
  /// Stage 1 and the stage-2 heads in one pass. The default (a detector without stage-2 heads,
  /// a test double) gives DetectTimed's grasps only.
  /// @throws as Detect.
  virtual DetectionOutput DetectAll(const cv::Mat& bgr, DetectionTiming* timing) {
    DetectionOutput out;
    out.grasps = DetectTimed(bgr, timing);
    return out;
  }
  /// Whether DetectAll fills `object_probability` / `object_boxes`.
  virtual bool HasSegmentation() const { return false; }
  virtual bool HasObjectBoxes() const { return false; }
  /// One line: backend, architecture, input size, device.
  virtual std::string Describe() const = 0;
  /// The model's configuration.
  virtual const ModelConfig& config() const = 0;
};

/// How a detector runs.
struct DetectorOptions {
  std::string device = "cpu";  ///< "cpu", "cuda" or "cuda:N".
  int threads = 2;             ///< Intra-op threads (process-wide setting). @pre ≥ 1.
  int max_detections = 0;      ///< Overrides the model's detections_per_image when > 0.
};

/// The Faster R-CNN grasp detector loaded from a checkpoint written by `TrainDetector`.
/// @throws DataError when the file is missing, not a graspkit checkpoint, or its weights do not
///   fit its configuration; std::invalid_argument for a bad device or thread count (CUDA asked for
///   but not available).
std::unique_ptr<GraspDetector> CreateGraspDetector(const std::filesystem::path& checkpoint,
                                                   const DetectorOptions& options = {});

/// The model configuration stored in a checkpoint (reads only that).
/// @throws DataError as CreateGraspDetector.
ModelConfig ReadCheckpointConfig(const std::filesystem::path& checkpoint);

/// Writes the model of `checkpoint` alone (weights and model configuration; no optimiser or training
/// state) to `out`, with floating-point weights stored as float16 when `half` (halves the file;
/// loading converts them back to float32). This is how models/default.pt is made.
/// @throws DataError as CreateGraspDetector, or when `out` cannot be written.
void ExportModel(const std::filesystem::path& checkpoint, const std::filesystem::path& out, bool half);

/// Number of trainable parameters of the detector built from `config`.
int64_t ParameterCount(const ModelConfig& config);

/// Median wall time (ms) of a plain ResNet-18 classifier forward pass (width 1, 1000 classes) on
/// one `height`×`width` image, after 2 warm-up runs: the reference beside which `bench detect`
/// reports the detector's time (SPEC §5 target).
double ReferenceResNet18ForwardMs(int height, int width, int iterations, const DetectorOptions& options);

}  // namespace graspkit::nets
