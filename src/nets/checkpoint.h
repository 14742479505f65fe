#pragma once
/// @file
/// Checkpoints: one file (LibTorch archive) holding the weights, the model configuration as JSON
/// (so a checkpoint knows its architecture), and, for training runs, the train configuration,
/// progress, history and optimiser state (resumable).

#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/optim/optimizer.h>

#include "graspkit/nets/grasp_detector.h"
#include "nets/grasp_rcnn.h"
#include "graspkit/nets/train_config.h"
#include "graspkit/nets/train.h"

namespace graspkit::nets {

/// Progress of a training run.
struct TrainState {
  TrainConfig config;
  int epoch = 0;                  ///< Epochs completed.
  int iteration_in_epoch = 0;     ///< Iterations completed in the current epoch.
  std::int64_t step = 0;          ///< Iterations completed in all.
  double wall_s = 0;
  bool finished = false;
  std::vector<EpochRecord> history;
};

/// Writes the checkpoint atomically (temporary file + rename). `state` and `optimizer` may be null.
/// @throws DataError when the file cannot be written.
void SaveCheckpoint(const std::filesystem::path& path, GraspRcnn& model, const TrainState* state = nullptr,
                    torch::optim::Optimizer* optimizer = nullptr);

/// A loaded checkpoint: the model (built from its stored configuration, on `device`, in eval mode).
struct LoadedCheckpoint {
  GraspRcnn model{nullptr};
  std::optional<TrainState> state;
};

/// A change to a checkpoint's stored configuration made before its model is built: inference
/// parameters only (rpn_post_nms_test, detections_per_image, ...), which the weights do not hold.
/// @pre it leaves the architecture as stored (ArchitectureDifferences empty).
using InferenceEdit = std::function<void(ModelConfig&)>;

/// With `edit`, the model is built from the stored configuration as edited, in the one read.
/// @throws DataError when the file is missing, not a graspkit checkpoint, or its weights do not
///   fit its stored configuration; std::invalid_argument when `edit` changes the architecture.
LoadedCheckpoint LoadCheckpoint(const std::filesystem::path& path, torch::Device device = torch::kCPU,
                                const InferenceEdit& edit = {});

/// Loads the checkpoint's weights into an existing model.
/// @throws DataError naming each architecture field that differs ("backbone_depth: 34 in the
///   checkpoint, 18 in the model"), or as LoadCheckpoint.
void LoadWeightsInto(GraspRcnn& model, const std::filesystem::path& path);

/// Restores the optimiser state saved beside the weights. @throws DataError when there is none.
void LoadOptimizerState(torch::optim::Optimizer& optimizer, const std::filesystem::path& path,
                        torch::Device device = torch::kCPU);

/// "cpu" / "cuda" / "cuda:N" → device. @throws std::invalid_argument for another string, or for
/// CUDA when LibTorch has no CUDA device.
torch::Device ParseDevice(const std::string& name);

/// Runs the model on one BGR image: letterbox onto the canvas, tensor, Detect, map back.
/// Ranked grasps in the image's pixels. The model must be in eval mode (no gradients are kept).
std::vector<Grasp> DetectWithModel(GraspRcnn& model, const cv::Mat& bgr, torch::Device device,
                                   double* model_ms = nullptr);
/// As DetectWithModel, with the stage-2 outputs (object probability map and boxes) in the image's
/// pixels where the model has those heads.
DetectionOutput DetectAllWithModel(GraspRcnn& model, const cv::Mat& bgr, torch::Device device,
                                   double* model_ms = nullptr);

}  // namespace graspkit::nets
