#pragma once
// What the detector commands (train, eval, detect, bench) share: the lab's architecture and
// training flags, the training progress printer.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/inference_detector.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train_config.h"
#include "graspkit/nets/train.h"
#include "graspkit/nets/train_run.h"
#include "graspkit/nets/zoom.h"

namespace graspkit::cli {

void RegisterTrain(CLI::App& app, Tier tier);   // cmd_train.cpp
void RegisterEval(CLI::App& app, Tier tier);    // cmd_eval.cpp
void RegisterDetect(CLI::App& app, Tier tier);  // cmd_detect.cpp

// The lab's architecture flags: a preset, optionally a JSON file, then individual overrides.
struct ModelFlags {
  std::string preset = "cpu", config_file;
  nets::ModelOverrides overrides;
  void Add(CLI::App* cmd);
  nets::ModelConfig Build() const;  // @throws what nets::ApplyModelOverrides throws
  // The first of these flags given on the command line ("--backbone"), empty when none was.
  std::string Given() const;

 private:
  std::vector<CLI::Option*> options_;
};

// The lab's training flags.
struct TrainFlags {
  nets::TrainConfig t;
  std::string schedule = "cosine";
  bool no_augment = false;
  void Add(CLI::App* cmd);
  nets::TrainConfig Build() const;
  std::string Given() const;  // as ModelFlags::Given

 private:
  std::vector<CLI::Option*> options_;
};

// The inference setting: --accurate, or the lab's levers --tta and --zoom (detect, eval, bench detect).
struct InferenceFlags {
  std::string tta = "none", zoom = "none";
  bool accurate = false;
  void AddAccurate(CLI::App* cmd);
  // --tta and --zoom; beside --accurate they exclude it. Returns the two options.
  std::vector<CLI::Option*> AddLevers(CLI::App* cmd);
  nets::InferenceOptions Build(
      const nets::DetectorOptions& detector) const;  // AccurateInference with --accurate
};

// Training progress on stderr: a redrawn bar on a terminal, one line every 10 iterations
// otherwise; after each epoch the CSV log and the plot are rewritten when their paths are set.
class Progress : public nets::TrainRunObserver {
 public:
  Progress(std::string csv, std::string plot, std::string monitor, bool quiet);
  void OnFolderLoaded(const std::string& dir, std::size_t images) override;  // "loaded N images from DIR"
  void OnTrainingStart(const nets::TrainMonitorSplit& sets, const nets::ModelConfig& model) override;  // its monitor
  void OnIteration(const nets::IterationReport& r) override;
  void OnMonitorProgress(int done, int total) override;
  void OnEpoch(const nets::EpochRecord& r, const std::vector<nets::EpochRecord>& history) override;
  bool quiet() const { return quiet_; }

 private:
  std::string csv_, plot_, monitor_;
  bool quiet_, tty_;
};

// The help line of --accurate (detect, eval): what it selects, what it costs, where it was measured.
inline constexpr const char* kAccurateHelp =
    "The measured best setting: four mirrored views and a second pass zoomed to the object's size, pooled. "
    "About 8x the time of a 640x480 frame; on Cornell (5 folds, J > 0.25, with the earlier fixed 224 px "
    "zoom) 89.5 % instead of 85.3 % image-wise, 88.4 % instead of 85.6 % on unseen objects. Large objects "
    "get no zoom, only the mirrored views";

}  // namespace graspkit::cli
