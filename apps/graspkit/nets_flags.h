#pragma once
// What the detector commands (cmd_nets.cpp, cmd_train.cpp, cmd_eval.cpp) share: the architecture
// and training flags, the training progress printer, small formatting helpers.
#ifdef GRASPKIT_HAS_NETS

#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train.h"
#include "graspkit/nets/zoom.h"

namespace graspkit::cli {

void RegisterTrain(CLI::App& app);  // cmd_train.cpp
void RegisterEval(CLI::App& app);   // cmd_eval.cpp

// Architecture flags: a preset, optionally a JSON file, then individual overrides.
struct ModelFlags {
  std::string preset = "cpu", config_file;
  nets::ModelOverrides overrides;
  void Add(CLI::App* cmd);
  // @throws what nets::ApplyModelOverrides throws.
  nets::ModelConfig Build() const;
  // The first of these flags given on the command line ("--backbone"), empty when none was.
  std::string Given() const;
  bool any() const { return !Given().empty(); }

 private:
  std::vector<CLI::Option*> options_;
};

struct TrainFlags {
  nets::TrainConfig t;
  std::string schedule = "cosine";
  bool no_augment = false;
  void Add(CLI::App* cmd);
  nets::TrainConfig Build() const;
  // The first of these flags given on the command line ("--epochs"), empty when none was.
  std::string Given() const;
  bool any() const { return !Given().empty(); }

 private:
  std::vector<CLI::Option*> options_;
};

// --zoom none|pool (the lab's eval, bench detect).
struct ZoomFlags {
  std::string mode = "none";
  void Add(CLI::App* cmd);
  nets::ZoomParams Build() const;
  CLI::Option* zoom = nullptr;  // --zoom, for excludes/needs
};

// Prints "loaded N images from DIR" on stderr after each folder (nothing when quiet).
nets::FolderLoaded LoadedPrinter(bool quiet);


// Training progress on stderr: a redrawn bar on a terminal, one line every 10 iterations
// otherwise; after each epoch the CSV log and the plot are rewritten when their paths are set.
class Progress : public nets::TrainObserver {
 public:
  Progress(std::string csv, std::string plot, std::string monitor, bool quiet);
  void OnIteration(const nets::IterationReport& r) override;
  void OnMonitorProgress(int done, int total) override;
  void OnEpoch(const nets::EpochRecord& r, const std::vector<nets::EpochRecord>& history) override;

 private:
  std::string csv_, plot_, monitor_;
  bool quiet_, tty_;
};

void PrintAccuracyTable(const std::map<std::string, double>& acc);
nets::DetectorOptions Options(const std::string& device, int threads);

}  // namespace graspkit::cli

#endif
