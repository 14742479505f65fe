// graspkit train: a recipe (the --config file and a few flags; in the lab every flag) →
// nets::RunTraining (graspkit/nets/train_run.h), progress on stderr, the result.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "graspkit/core/interrupt.h"
#include "graspkit/nets/distributed.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/train.h"
#include "graspkit/nets/train_run.h"
#include "nets_flags.h"

namespace graspkit::cli {
namespace {

// Ctrl-C during training stops at the next iteration boundary with a checkpoint.
class TrainProgress : public Progress {
 public:
  TrainProgress(std::string csv, std::string plot, bool quiet, std::string out)
      : Progress(std::move(csv), std::move(plot), "", quiet), out_(std::move(out)) {}
  void OnObjectMasks(const nets::ObjectMaskCounts& m) override {
    if (quiet()) return;
    std::fprintf(stderr, "object masks: %d from files, %d colour, %d from depth, %d images without (no stage-2 loss)\n",
                 m.from_file, m.from_colour, m.from_depth, m.without);
  }
  void OnTrainingStart(const nets::TrainMonitorSplit& sets, const nets::ModelConfig& model) override {
    ctrl_c_.emplace();  // before the line below: once it is out, Ctrl-C checkpoints
    Progress::OnTrainingStart(sets, model);
    if (quiet()) return;
    std::fprintf(stderr, "training on %zu images, monitoring %zu %s images; %lld parameters; checkpoint %s\n",
                 sets.train.size(), sets.monitor.size(), sets.monitor_name.c_str(),
                 static_cast<long long>(nets::ParameterCount(model)), out_.c_str());
  }
  bool ShouldStop() override { return ctrl_c_ && ctrl_c_->raised(); }
  void OnTrainingEnd(const nets::TrainResult&) override { ctrl_c_.reset(); }

 private:
  std::string out_;
  std::optional<ScopedInterruptFlag> ctrl_c_;
};

struct Opts {
  nets::TrainRunParams run;  // the flags that are RunTraining's parameters as they are
  std::string log, plot, config;
  bool json = false, quiet = false, print_config = false;
  nets::TrainOverrides overrides;  // the product's few training flags, over --config
  ModelFlags model;                // the lab's
  TrainFlags train;                // the lab's
};

// The recipe: the product's --config over the defaults, then its flags given; the lab's flags.
nets::TrainRecipe Recipe(const Opts& o, Tier tier) {
  if (tier == Tier::kLab) return {o.model.Build(), o.train.Build()};
  nets::TrainRecipe r;
  if (!o.config.empty()) r = nets::TrainRecipeFromJson(ReadJsonFile(o.config), o.config);
  r.train = nets::ApplyTrainOverrides(r.train, o.overrides);
  return r;
}

}  // namespace

void RegisterTrain(CLI::App& app, Tier tier) {
  auto* cmd = app.add_subcommand("train", "Train the grasp detector (resumable checkpoints)");
  auto o = std::make_shared<Opts>();
  cmd->add_option("--data", o->run.data, "Cornell folders (full layout or flat crop folders); all are used");
  cmd->add_option("-o,--out", o->run.out, "Checkpoint to write (also the resume point)");
  cmd->add_flag("--resume", o->run.resume, "Continue from --out when it exists");
  cmd->add_option("--export", o->run.export_path, "When finished, also write the model alone (float16) here");
  cmd->add_option("--masks", o->run.masks,
                  "Object masks for the stage-2 heads: auto (mask files, else colour), colour, depth or none")
      ->check(CLI::IsMember({"auto", "colour", "depth", "none"}));
  cmd->add_option("--log", o->log, "CSV log, one row per epoch");
  cmd->add_flag("--print-config", o->print_config, "Print the recipe as JSON and exit (edit it for --config)");
  if (tier == Tier::kProduct) {
    cmd->add_option("--config", o->config, "Recipe JSON (as --print-config writes; any subset of its keys)");
    cmd->add_option("--epochs", o->overrides.epochs, "Epochs (default 30)")->check(PositiveInt());
    cmd->add_option("--init", o->overrides.init_weights,
                    "Start from this checkpoint's weights (fine-tuning)");
    cmd->add_option("--device", o->overrides.device, "cpu, cuda or cuda:N");
    cmd->add_option("--threads", o->overrides.threads, "Threads (1 to 256)")->check(Threads());
    cmd->add_option("--accumulate", o->overrides.accumulate_steps,
                    "Sum K micro-batches before each step (a larger batch in the same memory)")
        ->check(PositiveInt());
  } else {
    cmd->add_option("--plot", o->plot, "PNG plot of loss and accuracy");
    cmd->add_option("--val-fraction", o->run.val_fraction, "Hold out this fraction of ids for validation")
        ->check(FiniteRange(0.0, 0.5));
    cmd->add_option("--split", o->run.split, "How ids are held out: image or object")
        ->check(CLI::IsMember({"image", "object"}));
    cmd->add_option("--monitor-images", o->run.monitor_images, "Without validation: training images monitored");
    o->model.Add(cmd);
    o->train.Add(cmd);
  }
  cmd->add_flag("--json", o->json, "Print the result as JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  cmd->callback([o, tier] {
    nets::TrainRunParams& p = o->run;
    p.recipe = Recipe(*o, tier);
    const nets::ModelConfig& model = p.recipe.model;
    const nets::TrainConfig& train = p.recipe.train;
    if (o->print_config) return PrintJson(nets::ToJson(p.recipe));
    if (p.data.empty()) throw UsageError("train: --data is required");
    // Launched by torchrun or srun: one rank of a data-parallel run; only rank 0 prints and writes.
    p.distributed = nets::DistributedEnvFromProcess();
    if (p.distributed.rank != 0) o->quiet = true;
    nets::CheckInitWeights(model, train);
    if (!p.resume || !std::filesystem::exists(p.out)) {
      const nets::BackboneWeightsReport bw = nets::CheckBackboneWeights(model, train);
      if (bw.tensors_loaded > 0 && !o->quiet) {
        std::fprintf(stderr, "loaded %d backbone tensors from %s%s\n", bw.tensors_loaded,
                     train.backbone_weights.c_str(), bw.unused.empty() ? "" : " (fc.* unused)");
      }
    }
    CheckWritableOutputFile(p.out);  // before any data loads
    if (!p.export_path.empty()) CheckWritableOutputFile(p.export_path);
    if (!o->log.empty()) CheckOutputFile(o->log);
    if (!o->plot.empty()) CheckImageOutput("--plot", o->plot);
    TrainProgress progress(o->log, o->plot, o->quiet, p.out.string());
    const nets::TrainRunResult r = nets::RunTraining(p, &progress);
    if (r.train.interrupted) {  // main prints "graspkit: <message>" and exits with 128 + SIGINT, as a shell
      throw CLI::RuntimeError("interrupted: checkpoint written to " + p.out.string() + " (resume with --resume)", 130);
    }
    if (p.distributed.rank != 0) return;  // rank 0 exports and reports the run
    PrintReport(o->json, nets::TrainRunJson(r, p), nets::FormatTrainRun(r, p));
  });
}

}  // namespace graspkit::cli
