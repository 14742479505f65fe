// graspkit train: flags → configurations, nets::TrainDetector, progress on stderr, the result.
#ifdef GRASPKIT_HAS_NETS
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/core/error.h"
#include "graspkit/core/interrupt.h"
#include "graspkit/core/text.h"
#include "graspkit/data/splits.h"
#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/labeled_image.h"
#include "graspkit/nets/train.h"
#include "nets_flags.h"

namespace graspkit::cli {

using nets::LabeledImage;
using nets::ModelConfig;
using nets::TrainConfig;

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

// A checkpoint path train can write, checked before any work: its folder is created (as the
// first checkpoint would) and must be writable. @throws DataError naming `out`.
// The one output rule (CheckOutputFile: the folder must exist), and the folder must be
// writable: checked before any data loads, not at the first checkpoint.
void CheckWritableOutput(const std::string& out) {
  CheckOutputFile(out);
  const std::filesystem::path parent =
      std::filesystem::path(out).has_parent_path() ? std::filesystem::path(out).parent_path() : ".";
  GRASPKIT_CHECK_DATA(::access(parent.c_str(), W_OK) == 0, "cannot write ", out, ": the folder ", parent.string(),
                      " is not writable (", std::strerror(errno), ")");
}

}  // namespace

void RegisterTrain(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train the Faster R-CNN grasp detector (SGD; resumable checkpoints)");
  struct Opts {
    std::vector<std::string> data;
    std::string out = "graspkit-model.pt", log, plot, split = "image", export_path, masks = "auto";
    double val_fraction = 0;
    int monitor_images = 64;
    bool resume = false, json = false, quiet = false, print_config = false;
    ModelFlags model;
    TrainFlags train;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--data", o->data, "Cornell folders (full layout or flat crop folders); all are used");
  cmd->add_flag("--print-config", o->print_config,
                "Print the resolved model and train configurations as JSON and exit (edit and pass back with "
                "--model-config)");
  cmd->add_option("-o,--out", o->out, "Checkpoint to write (also the resume point)");
  cmd->add_flag("--resume", o->resume, "Continue from --out when it exists (same architecture required)");
  cmd->add_option("--export", o->export_path,
                  "When the run has finished, also write the model alone (float16 weights, no optimiser state) here");
  cmd->add_option("--val-fraction", o->val_fraction, "Hold out this fraction of image ids for validation (0: none)")
      ->check(FiniteRange(0.0, 0.5));
  cmd->add_option("--split", o->split, "How ids are held out: image (seeded) or object (contiguous ids)")
      ->check(CLI::IsMember({"image", "object"}));
  cmd->add_option("--monitor-images", o->monitor_images,
                  "Without validation: training images whose accuracy is logged (labelled 'train')");
  cmd->add_option("--masks", o->masks,
                  "Object masks for the stage-2 heads: auto (pcdNNNNmask.png beside an image, else colour "
                  "pseudo-masks), colour, depth (plane fit) or none")
      ->check(CLI::IsMember({"auto", "colour", "depth", "none"}));
  cmd->add_option("--log", o->log, "CSV log, one row per epoch");
  cmd->add_option("--plot", o->plot, "PNG plot of loss and accuracy");
  cmd->add_flag("--json", o->json, "Print the result as JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  o->model.Add(cmd);
  o->train.Add(cmd);
  cmd->callback([o] {
    const ModelConfig model = o->model.Build();
    const TrainConfig train = o->train.Build();
    if (o->print_config) {
      PrintJson({{"model", nets::ToJson(model)}, {"train", nets::ToJson(train)}});
      return;
    }
    if (o->data.empty()) throw UsageError("train: --data is required");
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
    std::vector<LabeledImage> images = nets::LoadCornellImages(o->data, LoadedPrinter(o->quiet));
    const bool stage2 = model.segmentation_channels > 0 || model.center_channels > 0;
    const nets::ObjectMaskCounts masks = nets::AttachObjectMasks(
        images, stage2 ? nets::ParseObjectMaskSource(o->masks) : nets::ObjectMaskSource::kNone);
    if (stage2 && !o->quiet) {
      std::fprintf(stderr, "object masks: %d from files, %d colour, %d from depth, %d images without (no stage-2 loss)\n",
                   masks.from_file, masks.from_colour, masks.from_depth, masks.without);
    }
    const nets::TrainMonitorSplit sets =
        nets::SplitForTraining(images, o->val_fraction, o->split, train.seed, o->monitor_images);
    const std::vector<LabeledImage>&train_set = sets.train, &monitor = sets.monitor;
    const std::string& monitor_name = sets.monitor_name;
    std::optional<ScopedInterruptFlag> ctrl_c;
    ctrl_c.emplace();  // before the line below: once it is out, Ctrl-C checkpoints
    if (!o->quiet) {
      std::fprintf(stderr, "training on %zu images, monitoring %zu %s images; %lld parameters; checkpoint %s\n",
                   train_set.size(), monitor.size(), monitor_name.c_str(),
                   static_cast<long long>(nets::ParameterCount(model)), o->out.c_str());
    }
    InterruptibleProgress progress(*ctrl_c, o->log, o->plot, monitor_name, o->quiet);
    const nets::TrainResult r =
        nets::TrainDetector(model, train, train_set, monitor, {o->out, o->resume}, &progress);
    ctrl_c.reset();
    if (r.interrupted) {
      // main() prints "graspkit: <message>" and exits with the code (128 + SIGINT, as a shell).
      throw CLI::RuntimeError("interrupted: checkpoint written to " + o->out + " (resume with --resume)", 130);
    }
    if (!o->export_path.empty() && r.finished) nets::ExportModel(o->out, o->export_path, true);
    nlohmann::json last = nlohmann::json::object();
    if (!r.history.empty()) {
      const nets::EpochRecord& e = r.history.back();
      last = {{"epoch", e.epoch}, {"loss", e.loss.total}, {"monitor_images", e.monitor_images},
              {"monitor_accuracy", e.monitor_accuracy}};
    }
    if (o->json) {
      PrintJson({{"checkpoint", o->out},
                 {"exported", !o->export_path.empty() && r.finished ? nlohmann::json(o->export_path) : nlohmann::json(nullptr)},
                 {"finished", r.finished},
                 {"epochs_completed", r.epochs_completed},
                 {"steps", r.steps},
                 {"wall_s", r.wall_s},
                 {"train_images", train_set.size()},
                 {"object_masks", {{"from_file", masks.from_file}, {"from_colour", masks.from_colour}, {"from_depth", masks.from_depth},
                                   {"without", masks.without}}},
                 {"monitor_set", monitor_name},
                 {"last_epoch", last}});
    } else {
      std::printf("%s after %d epoch(s), %lld iterations, %s wall time; checkpoint %s\n",
                  r.finished ? "finished" : "stopped (time limit; run again with --resume)", r.epochs_completed,
                  static_cast<long long>(r.steps), FormatClock(r.wall_s).c_str(), o->out.c_str());
      if (!o->export_path.empty() && r.finished) std::printf("model exported to %s\n", o->export_path.c_str());
    }
  });
}

}  // namespace graspkit::cli

#endif  // GRASPKIT_HAS_NETS
