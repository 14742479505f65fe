// The detector commands' shared flags and progress printer (nets_flags.h), and RegisterNets.
#include <unistd.h>

#include <cstdio>
#include <limits>
#include <string>

#include "commands.h"
#include "graspkit/nets/train_log.h"
#include "nets_flags.h"

namespace graspkit::cli {

namespace {
std::string FirstGiven(const std::vector<CLI::Option*>& options) {
  for (const CLI::Option* opt : options) {
    if (opt->count() > 0) return opt->get_name();
  }
  return {};
}
}  // namespace

void ModelFlags::Add(CLI::App* cmd) {
  options_ = {
      cmd->add_option("--preset", preset, "Architecture preset: cpu or paper")->check(CLI::IsMember({"cpu", "paper"})),
      cmd->add_option("--model-config", config_file, "Model configuration JSON (strict; replaces the preset)"),
      cmd->add_option("--backbone", overrides.backbone_depth, "ResNet depth")
          ->check(IntRange(0, 1000))
          ->check(CLI::IsMember({18, 34, 50, 101})),
      cmd->add_option("--width", overrides.backbone_width, "Backbone channel multiplier")->check(Positive()),
      cmd->add_option("--pyramid", overrides.pyramid, "fpn | afpn")->check(CLI::IsMember({"fpn", "afpn"})),
      cmd->add_option("--channels", overrides.pyramid_channels, "Pyramid channels")->check(PositiveInt()),
      cmd->add_option("--head-hidden", overrides.head_hidden, "Grasp head width")->check(PositiveInt()),
      cmd->add_option("--input", overrides.input, "Network canvas WIDTHxHEIGHT"),
      cmd->add_option("--seg-channels", overrides.segmentation_channels, "Segmentation branch channels (0: none)")
          ->check(IntRange(0, 1024)),
      cmd->add_option("--center-channels", overrides.center_channels, "R-CenterNet head channels (0: none)")
          ->check(IntRange(0, 1024)),
      cmd->add_option("--center-backbone", overrides.center_backbone_channels,
                      "R-CenterNet on a backbone of its own with this many channels, 8 to 1024 (0: on P2)")
          ->check(IntRange(0, 1024))
          ->check(CLI::Validator(
              [](std::string& v) { return v == "0" || std::stoll(v) >= 8 ? std::string() : "expected 0 or 8 to 1024, got " + v; },
              "0 or 8..1024")),
  };
}

nets::ModelConfig ModelFlags::Build() const {
  const nets::ModelConfig base = config_file.empty() ? nets::ModelPreset(preset)
                                                     : nets::ModelConfigFromJson(ReadJsonFile(config_file), config_file);
  return nets::ApplyModelOverrides(base, overrides);
}

std::string ModelFlags::Given() const { return FirstGiven(options_); }

void TrainFlags::Add(CLI::App* cmd) {
  const int kMaxInt = std::numeric_limits<int>::max();
  options_ = {
      cmd->add_option("--epochs", t.epochs, "Epochs")->check(PositiveInt()),
      cmd->add_option("--batch", t.batch_size, "Images per step, all ranks together")->check(PositiveInt()),
      cmd->add_option("--accumulate", t.accumulate_steps, "Sum K micro-batches of batch/K images before each step")
          ->check(PositiveInt()),
      cmd->add_option("--lr", t.lr, "Peak learning rate (SGD)")->check(Finite()),
      cmd->add_option("--momentum", t.momentum, "SGD momentum")->check(Finite()),
      cmd->add_option("--weight-decay", t.weight_decay, "Weight decay")->check(Finite()),
      cmd->add_option("--warmup-iters", t.warmup_iters, "Linear warm-up iterations")->check(IntRange(0, kMaxInt)),
      cmd->add_option("--schedule", schedule, "cosine | step | constant")
          ->check(CLI::IsMember({"cosine", "step", "constant"})),
      cmd->add_option("--seed", t.seed, "Seed")->check(Seed()),
      cmd->add_option("--threads", t.threads, "Intra-op threads (1 to 256)")->check(Threads()),
      cmd->add_option("--device", t.device, "cpu | cuda | cuda:N"),
      cmd->add_option("--checkpoint-every", t.checkpoint_every_iters, "Also checkpoint every N iterations")
          ->check(IntRange(0, kMaxInt)),
      cmd->add_option("--monitor-every", t.monitor_every_epochs, "Measure accuracy every N epochs")->check(PositiveInt()),
      cmd->add_option("--max-minutes", t.max_minutes, "Stop with a checkpoint after this many minutes")->check(Finite()),
      cmd->add_flag("--no-augment", no_augment, "Train without augmentation"),
      cmd->add_option("--seg-weight", t.segmentation_weight, "Segmentation loss weight")->check(Finite()),
      cmd->add_option("--init", t.init_weights, "Start from this checkpoint's weights (same architecture)"),
      cmd->add_option("--backbone-weights", t.backbone_weights, "Start the backbone from torchvision weights"),
      cmd->add_option("--center-weight", t.center_weight, "R-CenterNet loss weight")->check(Finite()),
  };
}

std::string TrainFlags::Given() const { return FirstGiven(options_); }

nets::TrainConfig TrainFlags::Build() const {
  nets::TrainConfig c = t;
  c.schedule = nets::ParseLrSchedule(schedule);
  c.augment.enabled = !no_augment;
  c.Validate();
  return c;
}

void InferenceFlags::AddAccurate(CLI::App* cmd) { cmd->add_flag("--accurate", accurate, kAccurateHelp); }

std::vector<CLI::Option*> InferenceFlags::AddLevers(CLI::App* cmd) {
  std::vector<CLI::Option*> levers = {
      cmd->add_option("--tta", tta, "Test-time augmentation: none or flips (4 mirrored views)")
          ->check(CLI::IsMember({"none", "flips"})),
      cmd->add_option("--zoom", zoom,
                      "none, or pool: a second pass on a window around the best grasp, pooled")
          ->check(CLI::IsMember({"none", "pool"})),
  };
  if (cmd->get_option_no_throw("--accurate") != nullptr) {
    for (CLI::Option* lever : levers) lever->excludes("--accurate");
  }
  return levers;
}

nets::InferenceOptions InferenceFlags::Build(const nets::DetectorOptions& detector) const {
  if (accurate) return nets::AccurateInference(detector);
  nets::InferenceOptions o;
  o.detector = detector;
  o.tta = nets::ParseTtaMode(tta);
  o.zoom.mode = nets::ParseZoomMode(zoom);
  return o;
}

Progress::Progress(std::string csv, std::string plot, std::string monitor, bool quiet)
    : csv_(std::move(csv)), plot_(std::move(plot)), monitor_(std::move(monitor)), quiet_(quiet),
      tty_(isatty(fileno(stderr)) != 0) {}

void Progress::OnFolderLoaded(const std::string& dir, std::size_t n) {
  if (!quiet_) std::fprintf(stderr, "loaded %zu images from %s\n", n, dir.c_str());
}

void Progress::OnTrainingStart(const nets::TrainMonitorSplit& sets, const nets::ModelConfig&) {
  monitor_ = sets.monitor_name;
}

void Progress::OnIteration(const nets::IterationReport& r) {
  if (quiet_ || (!tty_ && r.iteration % 10 != 0 && r.iteration != r.iterations_per_epoch)) return;
  std::fprintf(stderr, "%s%s%s", tty_ ? "\r" : "", nets::FormatIterationLine(r).c_str(), tty_ ? "" : "\n");
  std::fflush(stderr);
}

void Progress::OnMonitorProgress(int done, int total) {
  if (quiet_ || !tty_) return;
  std::fprintf(stderr, "\r  measuring accuracy on %s images %d/%d%20s", monitor_.c_str(), done, total, "");
  std::fflush(stderr);
}

void Progress::OnEpoch(const nets::EpochRecord& r, const std::vector<nets::EpochRecord>& history) {
  if (!quiet_) std::fprintf(stderr, "%s%s%30s\n", tty_ ? "\r" : "", nets::FormatEpochLine(r, monitor_).c_str(), "");
  if (!csv_.empty()) WriteFileAtomic(csv_, nets::TrainLogCsv(history, monitor_));
  if (!plot_.empty()) WriteImageAtomic(plot_, nets::TrainPlot(history, monitor_));
}

void RegisterNets(CLI::App& app, Tier tier) {
  RegisterTrain(app, tier);
  RegisterEval(app, tier);
  RegisterDetect(app, tier);
}

}  // namespace graspkit::cli
