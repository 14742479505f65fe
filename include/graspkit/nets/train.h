#pragma once
/// @file
/// Training the grasp detector (SPEC §5): SGD with momentum and weight decay, linear warm-up then
/// a cosine/step schedule, augmentation that moves labels with pixels, checkpoints that carry the
/// configurations and the optimiser state (resumable, and deterministic given the seed), and
/// progress reported through an observer: the library never prints. No LibTorch in this header.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "graspkit/nets/distributed.h"
#include "graspkit/nets/labeled_image.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train_config.h"

namespace graspkit::nets {

/// The loss terms and their weighted sum (TrainConfig's stage-2 weights).
struct LossValues {
  double total = 0, rpn_objectness = 0, rpn_box = 0, head_class = 0, head_box = 0;
  double segmentation = 0, center = 0;  ///< Stage 2 (0 without heads or masks), unweighted.
};

/// One line of the training history (one epoch).
struct EpochRecord {
  int epoch = 0;            ///< 1-based.
  std::int64_t step = 0;    ///< Iterations done after this epoch.
  double lr = 0;            ///< At the epoch's last iteration.
  LossValues loss;          ///< Means over the epoch's iterations.
  double wall_s = 0;        ///< Training wall time so far (all invocations).
  int monitor_images = 0;   ///< 0 when accuracy was not measured this epoch.
  std::map<std::string, double> monitor_accuracy;  ///< "0.25" → top-1 accuracy on the monitor images.
};

/// Reported after every iteration.
struct IterationReport {
  int epoch = 0, epochs = 0;                   ///< 1-based epoch.
  int iteration = 0, iterations_per_epoch = 0; ///< 1-based within the epoch.
  std::int64_t step = 0, total_steps = 0;      ///< 1-based over the run.
  double lr = 0;
  LossValues loss;     ///< This iteration.
  LossValues running;  ///< Mean over the epoch so far.
  double seconds_per_iteration = 0;  ///< Mean over this invocation.
  double elapsed_s = 0, eta_s = 0;   ///< Of the whole run.
};

/// Receives progress; every method has an empty default.
class TrainObserver {
 public:
  virtual ~TrainObserver() = default;
  virtual void OnIteration(const IterationReport& /*report*/) {}
  virtual void OnEpoch(const EpochRecord& /*record*/, const std::vector<EpochRecord>& /*history*/) {}
  virtual void OnCheckpoint(const std::filesystem::path& /*path*/, std::int64_t /*step*/) {}
  virtual void OnMonitorProgress(int /*done*/, int /*total*/) {}
  /// Asked after every iteration: true stops the run at this iteration boundary with a
  /// checkpoint, as max_minutes does (TrainResult::interrupted). A signal handler's flag, say.
  virtual bool ShouldStop() { return false; }
};

/// Where the run keeps its checkpoint.
struct TrainRun {
  std::filesystem::path checkpoint;  ///< Written atomically, often (TrainConfig::checkpoint_every_iters).
  bool resume = false;               ///< Continue from `checkpoint` when it exists.
};

struct TrainResult {
  bool finished = false;      ///< False when stopped by max_minutes or ShouldStop (resume to continue).
  bool interrupted = false;   ///< Stopped early because TrainObserver::ShouldStop said so.
  int epochs_completed = 0;
  std::int64_t steps = 0;
  double wall_s = 0;          ///< All invocations together.
  std::vector<EpochRecord> history;
};

/// Trains the detector on `train` and measures top-1 accuracy (rectangle metric) on `monitor`
/// (may be empty) every `monitor_every_epochs` epochs and after the last.
/// Resuming requires the checkpoint's architecture to equal `model`'s; the train config given here
/// replaces the stored one (so epochs can be extended). Resuming a run that already has
/// `epochs` epochs returns it as it is, with `finished` set, and writes nothing — for a run
/// interrupted past that epoch, `finished` then means "stopped here" (how a snapshot is exported).
/// @throws std::invalid_argument for bad configs, an empty training set or a bad device;
///   DataError for an unreadable or mismatched checkpoint; std::runtime_error when the loss stays
///   non-finite.
///
/// `distributed` is the launcher's environment (DistributedEnvFromProcess). With world_size > 1
/// the run is data-parallel (docs/training.md): each rank trains its micro-batches of every step
/// (MicroBatchOf), the gradients are averaged by all-reduce, and only rank 0 writes the checkpoint
/// and calls the observer's reporting methods (ShouldStop is asked on every rank; any rank's stop,
/// and rank 0's max_minutes, stop all at the same iteration). Every rank must see the same
/// checkpoint to resume. @throws std::runtime_error, one line naming the rank and the cause, for a
/// failed rendezvous, ranks with other options or data, or a lost rank.
TrainResult TrainDetector(const ModelConfig& model, const TrainConfig& train_config,
                          const std::vector<LabeledImage>& train, const std::vector<LabeledImage>& monitor,
                          const TrainRun& run, TrainObserver* observer = nullptr,
                          const DistributedEnv& distributed = DistributedEnv{});

/// Checks TrainConfig::init_weights before any work: nothing to check when it is empty.
/// @throws DataError naming the file when it is missing or not a graspkit checkpoint, or each
///   architecture field where it differs from `model` ("init weights F: backbone_width: 0.5 vs 1").
void CheckInitWeights(const ModelConfig& model, const TrainConfig& train_config);

/// What TrainConfig::backbone_weights put into the backbone.
struct BackboneWeightsReport {
  int tensors_loaded = 0;           ///< Parameters and buffers copied (ResNet-18: 120).
  std::vector<std::string> unused;  ///< The file's tensors not loaded: the classifier (fc.*).
};

/// Checks TrainConfig::backbone_weights before any work by loading it into a backbone of
/// `model`'s architecture: nothing to check (an empty report) when it is empty.
/// @throws DataError naming the file and the problem: the model's backbone_width is not 1 or its
///   pixel_mean/pixel_std are not ImageNet's, the file is missing or not a torch.save state_dict,
///   a tensor is missing ("backbone weights F: no tensor layer2.0.conv1.weight") or of another
///   shape, or the file has tensors other than the backbone's and fc.*.
BackboneWeightsReport CheckBackboneWeights(const ModelConfig& model, const TrainConfig& train_config);

}  // namespace graspkit::nets
