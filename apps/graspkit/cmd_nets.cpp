// graspkit detect's and train/eval's shared pieces, and bench detect: the Faster R-CNN grasp
// detector (graspkit::nets). The commands live in cmd_detect.cpp, cmd_train.cpp, cmd_eval.cpp.
// No LibTorch header here: the library is reached through its public headers.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <tuple>

#include "commands.h"
#include "graspkit/data/cornell.h"

#ifdef GRASPKIT_HAS_NETS
#include "graspkit/core/stats.h"
#include "graspkit/nets/bench_detect.h"
#include "graspkit/nets/bench_train.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/model_lookup.h"
#include "graspkit/nets/train_log.h"
#include "nets_flags.h"
#include "graspkit/nets/inference_detector.h"
#endif

namespace graspkit::cli {

#ifdef GRASPKIT_HAS_NETS

// ------------------------------------------------------------------ shared flags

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
      cmd->add_option("--preset", preset, "Architecture preset: cpu (chosen by measurement, docs/detector.md) or "
                                          "paper (ResNet-101 + AFPN, 256 channels, 640x480)")
          ->check(CLI::IsMember({"cpu", "paper"})),
      cmd->add_option("--model-config", config_file, "Model configuration JSON (strict; replaces the preset)"),
      cmd->add_option("--backbone", overrides.backbone_depth, "ResNet depth")
          ->check(IntRange(0, 1000))
          ->check(CLI::IsMember({18, 34, 50, 101})),
      cmd->add_option("--width", overrides.backbone_width, "Backbone channel multiplier (1 = the paper's)")
          ->check(Positive()),
      cmd->add_option("--pyramid", overrides.pyramid, "fpn | afpn")->check(CLI::IsMember({"fpn", "afpn"})),
      cmd->add_option("--channels", overrides.pyramid_channels, "Pyramid channels")->check(PositiveInt()),
      cmd->add_option("--head-hidden", overrides.head_hidden, "Grasp head width")->check(PositiveInt()),
      cmd->add_option("--input", overrides.input, "Network canvas WIDTHxHEIGHT (images are letterboxed into it)"),
      cmd->add_option("--seg-channels", overrides.segmentation_channels,
                      "Channels of the ASPP segmentation branch (stage 2; 0: none)")
          ->check(IntRange(0, 1024)),
      cmd->add_option("--center-channels", overrides.center_channels,
                      "Channels of the R-CenterNet object-box head (stage 2; 0: none)")
          ->check(IntRange(0, 1024)),
      cmd->add_option("--center-backbone", overrides.center_backbone_channels,
                      "R-CenterNet on a small backbone of its own with this many channels, 8 to 1024 (0: on the "
                      "shared pyramid's P2)")
          ->check(IntRange(0, 1024))
          ->check(CLI::Validator(
              [](std::string& v) {
                return v == "0" || std::stoll(v) >= 8 ? std::string() : "expected 0 or 8 to 1024, got " + v;
              },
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
      cmd->add_option("--batch", t.batch_size, "Images per iteration (the paper: 12)")->check(PositiveInt()),
      cmd->add_option("--lr", t.lr, "Peak learning rate (SGD; the paper: 0.01)")->check(Finite()),
      cmd->add_option("--momentum", t.momentum, "SGD momentum")->check(Finite()),
      cmd->add_option("--weight-decay", t.weight_decay, "Weight decay")->check(Finite()),
      cmd->add_option("--warmup-iters", t.warmup_iters, "Linear warm-up iterations")->check(IntRange(0, kMaxInt)),
      cmd->add_option("--schedule", schedule, "cosine | step | constant")
          ->check(CLI::IsMember({"cosine", "step", "constant"})),
      cmd->add_option("--seed", t.seed, "Seed (initial weights, order, augmentation)")->check(Seed()),
      cmd->add_option("--threads", t.threads, "Intra-op threads (1 to 256)")->check(Threads()),
      cmd->add_option("--device", t.device, "cpu | cuda | cuda:N"),
      cmd->add_option("--checkpoint-every", t.checkpoint_every_iters,
                      "Also checkpoint every N iterations (0: per epoch only)")
          ->check(IntRange(0, kMaxInt)),
      cmd->add_option("--monitor-every", t.monitor_every_epochs, "Measure accuracy every N epochs")
          ->check(PositiveInt()),
      cmd->add_option("--max-minutes", t.max_minutes, "Stop with a checkpoint after this many minutes (resume later)")
          ->check(Finite()),
      cmd->add_flag("--no-augment", no_augment, "Train without augmentation"),
      cmd->add_option("--seg-weight", t.segmentation_weight, "Loss weight of the segmentation branch (stage 2)")
          ->check(Finite()),
      cmd->add_option("--init", t.init_weights,
                      "Start from this checkpoint's weights (same architecture; fresh optimiser and schedule)"),
      cmd->add_option("--backbone-weights", t.backbone_weights,
                      "Start the ResNet backbone from torchvision weights: a torch.save(model.state_dict()) file, "
                      "e.g. ImageNet's (needs --width 1; not with --init)"),
      cmd->add_option("--center-weight", t.center_weight, "Loss weight of the R-CenterNet head (stage 2)")
          ->check(Finite()),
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

// ------------------------------------------------------------------ progress

nets::FolderLoaded LoadedPrinter(bool quiet) {
  if (quiet) return {};
  return [](const std::string& dir, std::size_t n) { std::fprintf(stderr, "loaded %zu images from %s\n", n, dir.c_str()); };
}

Progress::Progress(std::string csv, std::string plot, std::string monitor, bool quiet)
    : csv_(std::move(csv)), plot_(std::move(plot)), monitor_(std::move(monitor)), quiet_(quiet),
      tty_(isatty(fileno(stderr)) != 0) {}

void Progress::OnIteration(const nets::IterationReport& r) {
  if (quiet_) return;
  const int every = 10;
  if (!tty_ && r.iteration % every != 0 && r.iteration != r.iterations_per_epoch) return;
  std::fprintf(stderr, "%s%s%s", tty_ ? "\r" : "", nets::FormatIterationLine(r).c_str(), tty_ ? "" : "\n");
  std::fflush(stderr);
}

void Progress::OnMonitorProgress(int done, int total) {
  if (quiet_ || !tty_) return;
  std::fprintf(stderr, "\r  measuring accuracy on %s images %d/%d%20s", monitor_.c_str(), done, total, "");
  std::fflush(stderr);
}

void Progress::OnEpoch(const nets::EpochRecord& r, const std::vector<nets::EpochRecord>& history) {
  if (!quiet_) {
    std::fprintf(stderr, "%s%s", tty_ ? "\r" : "", nets::FormatEpochLine(r, monitor_).c_str());
    std::fprintf(stderr, "%30s\n", "");
  }
  if (!csv_.empty()) WriteTextFileAtomic(csv_, nets::TrainLogCsv(history, monitor_));
  if (!plot_.empty()) WriteImageAtomic(plot_, nets::TrainPlot(history, monitor_));
}

void PrintAccuracyTable(const std::map<std::string, double>& acc) {
  std::printf("%-10s %s\n", "Jaccard >", "top-1 accuracy (|dtheta| < 30 deg)");
  for (const auto& [j, a] : acc) std::printf("%-10s %.4f\n", j.c_str(), a);
}

void ZoomFlags::Add(CLI::App* cmd) {
  zoom = cmd->add_option("--zoom", mode,
                         "Coarse to fine: none, or pool (re-detect in a window around the first pass's best grasp "
                         "where it magnifies, and pool the two passes by agreement; one more forward pass)")
             ->check(CLI::IsMember({"none", "pool"}));
}

nets::ZoomParams ZoomFlags::Build() const {
  nets::ZoomParams z;
  z.mode = nets::ParseZoomMode(mode);
  return z;
}

nets::DetectorOptions Options(const std::string& device, int threads) {
  nets::DetectorOptions o;
  o.device = device;
  o.threads = threads;
  return o;
}

void RegisterNets(CLI::App& app) {
  RegisterTrain(app);
  RegisterEval(app);
  RegisterDetect(app);
  RegisterCompare(app);
}

// ------------------------------------------------------------------ bench detect

void RegisterBenchDetect(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "detect", "Time grasp detection on a 640x480 image beside a plain ResNet-18 forward pass (same run, same threads)");
  struct Opts {
    std::string model, image, device = "cpu", tta = "none";
    int iterations = 20, threads = 2;
    bool json = false;
    ZoomFlags zoom;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped models/default.pt)");
  cmd->add_option("--tta", o->tta, "Time the detector with test-time augmentation: none or flips")
      ->check(CLI::IsMember({"none", "flips"}));
  o->zoom.Add(cmd);
  cmd->add_option("--image", o->image, "RGB image (default: a seeded random 640x480 image)");
  cmd->add_option("--iterations", o->iterations, "Timed runs of each")->check(IntRange(1, 10000));
  cmd->add_option("--threads", o->threads, "Threads (1 to 256)")->check(Threads());
  cmd->add_option("--device", o->device, "cpu | cuda | cuda:N");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const cv::Mat image = o->image.empty() ? nets::DefaultBenchImage() : ReadRgbImage(o->image);
    const std::filesystem::path model = nets::ResolveModelPath(o->model);
    nets::InferenceOptions inference;
    inference.zoom = o->zoom.Build();
    inference.detector = Options(o->device, o->threads);
    inference.tta = nets::ParseTtaMode(o->tta);
    const nets::DetectorOptions& options = inference.detector;
    auto detector = nets::CreateInferenceDetector(model, inference);
    nets::DetectBenchParams params;
    params.iterations = o->iterations;
    if (!o->image.empty()) params.image_file = o->image;
    const nets::DetectBenchResult b = nets::BenchDetect(*detector, image, options, params);
    if (o->json) {
      nlohmann::json j = nets::BenchDetectJson(b, model);
      j["tta"] = o->tta;
      j["zoom"] = {{"mode", o->zoom.mode}};
      PrintJson(j);
    } else {
      if (o->tta != "none" || o->zoom.mode != "none") {
        std::printf("detector: test-time augmentation %s, zoom %s\n", o->tta.c_str(), o->zoom.mode.c_str());
      }
      std::printf("%s", nets::FormatBenchDetectReport(b).c_str());
    }
  });
}

// ------------------------------------------------------------------ bench train

void RegisterBenchTrain(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "train", "Time a training step (forward, backward, SGD) on a synthetic batch of 640x480 images");
  struct Opts {
    ModelFlags model;
    int iterations = 10, batch = 4, threads = 2;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  o->model.Add(cmd);
  cmd->add_option("--iterations", o->iterations, "Timed steps (after one warm-up step)")
      ->check(IntRange(1, 10000));
  cmd->add_option("--batch", o->batch, "Images per step")->check(PositiveInt());
  cmd->add_option("--threads", o->threads, "Threads (1 to 256)")->check(Threads());
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    nets::TrainBenchParams params;
    params.iterations = o->iterations;
    params.batch = o->batch;
    params.threads = o->threads;
    const nets::TrainBenchResult r = nets::BenchTrain(o->model.Build(), params);
    if (o->json) {
      PrintJson(nets::BenchTrainJson(r));
    } else {
      std::printf("%s", nets::FormatBenchTrainReport(r).c_str());
    }
  });
}

#else  // built without GRASPKIT_WITH_NETS: the commands are there and say how to get them

namespace {
void RegisterUnbuilt(CLI::App& parent, const std::string& name, const std::string& full) {
  auto* cmd = parent.add_subcommand(name, "(not built: configure with -DGRASPKIT_WITH_NETS=ON)");
  cmd->allow_extras();
  cmd->callback([full] { throw UsageError(full + ": built without the detector (-DGRASPKIT_WITH_NETS=OFF)"); });
}
}  // namespace

void RegisterNets(CLI::App& app) {
  for (const char* name : {"train", "eval", "detect", "compare", "misses", "folds-export"}) {
    RegisterUnbuilt(app, name, std::string("graspkit ") + name);
  }
}

void RegisterBenchDetect(CLI::App& bench) { RegisterUnbuilt(bench, "detect", "graspkit bench detect"); }
void RegisterBenchTrain(CLI::App& bench) { RegisterUnbuilt(bench, "train", "graspkit bench train"); }

#endif

}  // namespace graspkit::cli
