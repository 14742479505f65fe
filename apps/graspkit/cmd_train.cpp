// graspkit train: a recipe (the --config file and a few flags; in the lab every flag) →
// nets::TrainDetector, progress on stderr, the result.
#ifdef GRASPKIT_HAS_NETS
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/core/interrupt.h"
#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/distributed.h"
#include "graspkit/nets/train.h"
#include "graspkit/nets/train_log.h"
#include "nets_flags.h"

namespace graspkit::cli {
namespace {

// Ctrl-C during training stops at the next iteration boundary with a checkpoint.
class InterruptibleProgress : public Progress {
 public:
  InterruptibleProgress(const ScopedInterruptFlag& flag, std::string csv, std::string plot, std::string monitor,
                        bool quiet)
      : Progress(std::move(csv), std::move(plot), std::move(monitor), quiet), flag_(flag) {}
  bool ShouldStop() override { return flag_.raised(); }

 private:
  const ScopedInterruptFlag& flag_;
};

// CheckOutputFile, and the folder must be writable: checked before any data loads.
void CheckWritableOutput(const std::string& out) {
  CheckOutputFile(out);
  const std::filesystem::path p(out), parent = p.has_parent_path() ? p.parent_path() : ".";
  GRASPKIT_CHECK_DATA(::access(parent.c_str(), W_OK) == 0, "cannot write ", out, ": the folder ", parent.string(),
                      " is not writable (", std::strerror(errno), ")");
}

struct Opts {
  std::vector<std::string> data;
  std::string out = "graspkit-model.pt", log, plot, split = "image", export_path, masks = "auto", config;
  double val_fraction = 0;
  int monitor_images = 64;
  bool resume = false, json = false, quiet = false, print_config = false;
  ModelFlags model;  // the lab's
  TrainFlags train;  // the lab's; the product's few flags write into train.t
};

// The recipe: the product's --config over the defaults, then its flags given; the lab's flags.
nets::TrainRecipe Recipe(const Opts& o, const CLI::App& cmd, Tier tier) {
  nets::TrainRecipe r;
  if (tier == Tier::kLab) return {o.model.Build(), o.train.Build()};
  if (!o.config.empty()) r = nets::TrainRecipeFromJson(ReadJsonFile(o.config), o.config);
  if (cmd.count("--epochs")) r.train.epochs = o.train.t.epochs;
  if (cmd.count("--init")) r.train.init_weights = o.train.t.init_weights;
  if (cmd.count("--device")) r.train.device = o.train.t.device;
  if (cmd.count("--threads")) r.train.threads = o.train.t.threads;
  if (cmd.count("--accumulate")) r.train.accumulate_steps = o.train.t.accumulate_steps;
  r.train.Validate();
  return r;
}

}  // namespace

void RegisterTrain(CLI::App& app, Tier tier) {
  auto* cmd = app.add_subcommand("train", "Train the grasp detector (resumable checkpoints)");
  auto o = std::make_shared<Opts>();
  cmd->add_option("--data", o->data, "Cornell folders (full layout or flat crop folders); all are used");
  cmd->add_option("-o,--out", o->out, "Checkpoint to write (also the resume point)");
  cmd->add_flag("--resume", o->resume, "Continue from --out when it exists");
  cmd->add_option("--export", o->export_path, "When finished, also write the model alone (float16) here");
  cmd->add_option("--masks", o->masks,
                  "Object masks for the stage-2 heads: auto (mask files, else colour), colour, depth or none")
      ->check(CLI::IsMember({"auto", "colour", "depth", "none"}));
  cmd->add_option("--log", o->log, "CSV log, one row per epoch");
  cmd->add_flag("--print-config", o->print_config, "Print the recipe as JSON and exit (edit it for --config)");
  if (tier == Tier::kProduct) {
    cmd->add_option("--config", o->config, "Recipe JSON (as --print-config writes; any subset of its keys)");
    cmd->add_option("--epochs", o->train.t.epochs, "Epochs (default 30)")->check(PositiveInt());
    cmd->add_option("--init", o->train.t.init_weights, "Start from this checkpoint's weights (fine-tuning)");
    cmd->add_option("--device", o->train.t.device, "cpu, cuda or cuda:N");
    cmd->add_option("--threads", o->train.t.threads, "Threads (1 to 256)")->check(Threads());
    cmd->add_option("--accumulate", o->train.t.accumulate_steps,
                    "Sum K micro-batches before each step (a larger batch in the same memory)")
        ->check(PositiveInt());
  } else {
    cmd->add_option("--plot", o->plot, "PNG plot of loss and accuracy");
    cmd->add_option("--val-fraction", o->val_fraction, "Hold out this fraction of ids for validation")
        ->check(FiniteRange(0.0, 0.5));
    cmd->add_option("--split", o->split, "How ids are held out: image or object")
        ->check(CLI::IsMember({"image", "object"}));
    cmd->add_option("--monitor-images", o->monitor_images, "Without validation: training images monitored");
    o->model.Add(cmd);
    o->train.Add(cmd);
  }
  cmd->add_flag("--json", o->json, "Print the result as JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  cmd->callback([o, cmd, tier] {
    const nets::TrainRecipe recipe = Recipe(*o, *cmd, tier);
    const nets::ModelConfig& model = recipe.model;
    const nets::TrainConfig& train = recipe.train;
    if (o->print_config) return PrintJson(nets::ToJson(recipe));
    if (o->data.empty()) throw UsageError("train: --data is required");
    // Launched by torchrun or srun: one rank of a data-parallel run; only rank 0 prints and writes.
    const nets::DistributedEnv dist = nets::DistributedEnvFromProcess();
    if (dist.rank != 0) o->quiet = true;
    nets::CheckInitWeights(model, train);
    if (!o->resume || !std::filesystem::exists(o->out)) {
      const nets::BackboneWeightsReport bw = nets::CheckBackboneWeights(model, train);
      if (bw.tensors_loaded > 0 && !o->quiet) {
        std::fprintf(stderr, "loaded %d backbone tensors from %s%s\n", bw.tensors_loaded,
                     train.backbone_weights.c_str(), bw.unused.empty() ? "" : " (fc.* unused)");
      }
    }
    CheckWritableOutput(o->out);
    if (!o->export_path.empty()) CheckWritableOutput(o->export_path);
    if (!o->log.empty()) CheckOutputFile(o->log);
    if (!o->plot.empty()) {
      CheckImageOutput("--plot", o->plot);
      CheckOutputFile(o->plot);
    }
    std::vector<nets::LabeledImage> images = nets::LoadCornellImages(o->data, LoadedPrinter(o->quiet));
    const bool stage2 = model.segmentation_channels > 0 || model.center_channels > 0;
    const nets::ObjectMaskCounts masks = nets::AttachObjectMasks(
        images, stage2 ? nets::ParseObjectMaskSource(o->masks) : nets::ObjectMaskSource::kNone);
    if (stage2 && !o->quiet) {
      std::fprintf(stderr, "object masks: %d from files, %d colour, %d from depth, %d images without (no stage-2 loss)\n",
                   masks.from_file, masks.from_colour, masks.from_depth, masks.without);
    }
    const nets::TrainMonitorSplit sets =
        nets::SplitForTraining(images, o->val_fraction, o->split, train.seed, o->monitor_images);
    std::optional<ScopedInterruptFlag> ctrl_c;
    ctrl_c.emplace();  // before the line below: once it is out, Ctrl-C checkpoints
    if (!o->quiet) {
      std::fprintf(stderr, "training on %zu images, monitoring %zu %s images; %lld parameters; checkpoint %s\n",
                   sets.train.size(), sets.monitor.size(), sets.monitor_name.c_str(),
                   static_cast<long long>(nets::ParameterCount(model)), o->out.c_str());
    }
    InterruptibleProgress progress(*ctrl_c, o->log, o->plot, sets.monitor_name, o->quiet);
    const nets::TrainResult r = nets::TrainDetector(model, train, sets.train, sets.monitor, {o->out, o->resume}, &progress,
                                                  dist);
    ctrl_c.reset();
    if (r.interrupted) {  // main prints "graspkit: <message>" and exits with 128 + SIGINT, as a shell
      throw CLI::RuntimeError("interrupted: checkpoint written to " + o->out + " (resume with --resume)", 130);
    }
    if (dist.rank != 0) return;  // rank 0 exports and reports the run
    const bool exported = !o->export_path.empty() && r.finished;
    if (exported) nets::ExportModel(o->out, o->export_path, true);
    if (!o->json) {
      std::printf("%s", nets::FormatTrainResult(r, o->out).c_str());
      if (exported) std::printf("model exported to %s\n", o->export_path.c_str());
      return;
    }
    nlohmann::json j = nets::TrainResultJson(r);
    j["checkpoint"] = o->out;
    j["exported"] = exported ? nlohmann::json(o->export_path) : nlohmann::json(nullptr);
    j["train_images"] = sets.train.size();
    j["object_masks"] = {{"from_file", masks.from_file}, {"from_colour", masks.from_colour},
                         {"from_depth", masks.from_depth}, {"without", masks.without}};
    j["monitor_set"] = sets.monitor_name;
    PrintJson(j);
  });
}

}  // namespace graspkit::cli

#endif  // GRASPKIT_HAS_NETS
