// graspkit eval: top-1 accuracy of a model on folders (nets::Evaluate); in the lab also k-fold
// cross-validation (nets::CrossValidate) and its levers. Here: flags → parameters, progress on
// stderr, printing; with --misses the misses' CSV and contact sheet.
#ifdef GRASPKIT_HAS_NETS
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "graspkit/data/splits.h"
#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/cross_validate.h"
#include "graspkit/nets/distributed.h"
#include "graspkit/nets/fold_file.h"
#include "graspkit/nets/inference_detector.h"
#include "graspkit/nets/miss_table.h"
#include "graspkit/nets/model_lookup.h"
#include "graspkit/pipeline/grasp_pipeline.h"
#include "nets_flags.h"

namespace graspkit::cli {
namespace {

using nets::LabeledImage;

// Each fold's progress on stderr; its training through Progress.
class FoldProgress : public nets::CrossValidationObserver {
 public:
  explicit FoldProgress(bool quiet) : quiet_(quiet), train_("", "", "val", quiet) {}
  void OnFoldTraining(int fold, int folds, std::size_t train_images, std::size_t test_images) override {
    if (!quiet_) std::fprintf(stderr, "fold %d/%d: training on %zu images, testing on %zu\n", fold + 1, folds, train_images, test_images);
  }
  nets::TrainObserver* FoldTrainObserver(int) override { return &train_; }
  void OnFoldRescoring(int fold, int folds, const std::filesystem::path& checkpoint) override {
    if (!quiet_) std::fprintf(stderr, "fold %d/%d: scoring %s again\n", fold + 1, folds, checkpoint.c_str());
  }

 private:
  bool quiet_;
  Progress train_;
};

struct Opts {
  std::vector<std::string> data, train_extra;
  std::string model_path, split = "image", work, device = "cpu", per_image, variant = "fused", score_into, misses,
      tta = "none";
  int folds = 0, threads = 2, misses_count = 24;
  bool json = false, quiet = false, rescore = false, accurate = false;
  ModelFlags model;
  TrainFlags train;
  ZoomFlags zoom;
};

// The lab's protocol flags (k-fold training and scoring, the levers).
void AddLabOptions(CLI::App* cmd, Opts& o) {
  auto* folds = cmd->add_option("--folds", o.folds, "k-fold cross-validation: train on k-1 folds, test the other")
                    ->check(IntRange(2, 20))
                    ->excludes("--model");
  cmd->add_option("--train-extra", o.train_extra, "With --folds: folders added to every fold's training set, never tested")
      ->needs(folds);
  cmd->add_option("--split", o.split, "Folds by image (seeded ids) or object (contiguous id blocks)")
      ->check(CLI::IsMember({"image", "object"}));
  cmd->add_option("--work", o.work, "Folder for fold checkpoints and results (default folds-SPLIT-K); rerun to resume");
  auto* rescore = cmd->add_flag("--rescore", o.rescore, "With --folds: score the finished folds again, per image");
  cmd->add_option("--score-into", o.score_into,
                  "With --folds and a lever (--variant, --tta, --zoom, --accurate): score the finished folds of --work "
                  "with it into this work folder, for compare; trains nothing")
      ->needs(folds)
      ->excludes(rescore);
  cmd->add_option("--tta", o.tta, "Test-time augmentation: none or flips (4 mirrored views)")
      ->check(CLI::IsMember({"none", "flips"}))
      ->excludes(rescore)
      ->excludes("--accurate");
  o.zoom.Add(cmd);
  o.zoom.zoom->excludes(rescore)->excludes("--accurate");
  cmd->add_option("--misses-count", o.misses_count, "Misses on the contact sheet (1 to 1000)")->check(IntRange(1, 1000));
  o.model.Add(cmd);
  o.train.Add(cmd);
}

}  // namespace

void RegisterEval(CLI::App& app, Tier tier) {
  const bool lab = tier == Tier::kLab;
  auto* cmd = app.add_subcommand(
      "eval", lab ? "Top-1 accuracy of a model, or k-fold cross-validation (--folds) and its levers"
                  : "Top-1 accuracy of a model on Cornell folders (rectangle metric, J > 0.25 to 0.40)");
  auto o = std::make_shared<Opts>();
  cmd->add_option("--data", o->data, "Cornell folders (full frames and flat crop folders)")->required();
  cmd->add_option("--model", o->model_path, "Checkpoint (default: $GRASPKIT_MODEL or the shipped model)");
  cmd->add_flag("--accurate", o->accurate, kAccurateHelp);
  auto* variant =
      cmd->add_option("--variant", o->variant,
                      lab ? "Scored grasp: stage1, selected, fused (default) or refined (folds: top-1 unless given)"
                          : "Scored grasp: fused (the best on an object, angle fused with its box; default) or refined")
          ->check(lab ? CLI::IsMember({"stage1", "selected", "fused", "refined"}) : CLI::IsMember({"fused", "refined"}));
  cmd->add_option("--per-image", o->per_image, "Also write each image's score here (CSV)");
  cmd->add_option("--misses", o->misses, "Write misses.csv and misses.png (the worst misses) into this folder");
  cmd->add_option(lab ? "--eval-threads" : "--threads", o->threads, "Threads (1 to 256)")->check(Threads());
  cmd->add_option(lab ? "--eval-device" : "--device", o->device, "cpu, cuda or cuda:N");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  if (lab) AddLabOptions(cmd, *o);
  cmd->callback([o, variant] {
    nets::InferenceOptions inference;
    inference.detector = Options(o->device, o->threads);
    if (o->accurate) {
      inference = nets::AccurateInference(inference.detector);
    } else {
      inference.zoom = o->zoom.Build();
      inference.tta = nets::ParseTtaMode(o->tta);
    }
    const bool folds = o->folds != 0;
    if (o->rescore && !folds) throw UsageError("--rescore needs --folds");
    // k-fold training launched by torchrun or srun: each fold trains data-parallel; rank 0 reports.
    const nets::DistributedEnv dist = folds ? nets::DistributedEnvFromProcess() : nets::DistributedEnv{};
    if (dist.rank != 0) o->quiet = true;
    if (!o->score_into.empty() && variant->count() == 0 && inference.tta == nets::TtaMode::kNone &&
        inference.zoom.mode == nets::ZoomMode::kNone) {
      throw UsageError("--score-into needs --variant, --tta, --zoom or --accurate");
    }
    // One checkpoint is scored as it is: architecture and training flags would be ignored.
    const std::string model = o->model_path.empty() ? "the default model" : "the model " + o->model_path;
    if (!folds && !o->model.Given().empty()) {
      throw UsageError(o->model.Given() + ": " + model + " fixes the architecture; architecture flags need --folds");
    }
    if (!folds && !o->train.Given().empty()) {
      throw UsageError(o->train.Given() + ": " + model + " is only scored; training flags need --folds");
    }
    if (!o->per_image.empty()) CheckOutputFile(o->per_image);
    if (!o->misses.empty()) PrepareOutputFolder("--misses", o->misses);
    // --rescore only reads a finished work folder: CrossValidate refuses one without protocol.json.
    if (folds && !o->work.empty() && !o->rescore && o->score_into.empty()) PrepareOutputFolder("--work", o->work);
    if (!o->score_into.empty()) PrepareOutputFolder("--score-into", o->score_into);
    const bool trains = folds && !o->rescore && o->score_into.empty();
    // Scoring streams the pixels (memory bounded by one image); training decodes them.
    std::vector<LabeledImage> images = nets::LoadCornellImages(
        o->data, LoadedPrinter(o->quiet), folds ? nets::ImagePixels::kDecoded : nets::ImagePixels::kStreamed);
    std::vector<LabeledImage> train_extra;
    if (!o->train_extra.empty()) {
      train_extra = nets::LoadCornellImages(o->train_extra, LoadedPrinter(o->quiet),
                                            trains ? nets::ImagePixels::kDecoded : nets::ImagePixels::kStreamed);
    }
    std::filesystem::path path;
    std::unique_ptr<nets::GraspDetector> detector;
    if (!folds) {
      path = nets::ResolveModelPath(o->model_path);
      detector = nets::CreateInferenceDetector(path, inference);
    }
    const nets::ModelConfig model_config = detector ? detector->config() : o->model.Build();
    // The stage-2 heads train and are scored on the masks beside the images or fitted to their depth.
    if (model_config.segmentation_channels > 0 || model_config.center_channels > 0) {
      for (std::vector<LabeledImage>* set : {&images, &train_extra}) {
        if (set->empty() || (set == &train_extra && !trains)) continue;
        const nets::ObjectMaskCounts m = nets::AttachObjectMasks(*set, nets::ObjectMaskSource::kAuto);
        if (!o->quiet) {
          std::fprintf(stderr, "object masks%s: %d from files, %d colour, %d from depth, %d images without\n",
                       set == &images ? "" : " (--train-extra)", m.from_file, m.from_colour, m.from_depth, m.without);
        }
      }
    }
    PipelineParams selection;
    selection.variant = ParseGraspVariant(o->variant);
    nlohmann::json out;
    std::vector<std::pair<int, std::vector<nets::ScoredImage>>> per_image;  // (fold or -1, its images)
    if (!folds) {
      if (!o->quiet) std::fprintf(stderr, "%s\n", detector->Describe().c_str());
      const bool tty = !o->quiet && isatty(fileno(stderr));
      const nets::EvaluationResult r = nets::Evaluate(
          *detector, images, [tty](int done, int total) { if (tty) std::fprintf(stderr, "\r  %d/%d", done, total); },
          MakeGraspChooser(selection, detector->config()));
      if (tty) std::fprintf(stderr, "\n");
      out = nets::EvaluationSummaryJson(r, path);
      out["variant"] = o->variant;
      out["inference"] = nets::ScoredVariantName(o->variant, inference);
      if (r.mask_iou.images > 0) out["mask_iou"] = nets::MaskIouJson(r);
      if (r.object_boxes.images > 0) out["object_boxes"] = nets::ObjectBoxJson(r);
      per_image.emplace_back(-1, nets::ToScoredImages(r));
    } else {
      nets::CrossValidationParams params;
      params.model = model_config;
      params.train = o->train.Build();
      nets::CheckInitWeights(params.model, params.train);
      nets::CheckBackboneWeights(params.model, params.train);
      params.folds = o->folds;
      params.split = ParseSplitKind(o->split);
      params.work = o->work.empty() ? std::filesystem::path("folds-" + o->split + "-" + std::to_string(o->folds)) : std::filesystem::path(o->work);
      params.eval = inference.detector;
      params.tta = inference.tta;
      params.zoom = inference.zoom;
      params.rescore = o->rescore;
      params.train_extra = std::move(train_extra);
      params.collect_per_image = !o->per_image.empty() || !o->misses.empty();
      if (variant->count() > 0) {
        params.choose = MakeGraspChooser(selection, params.model);
        params.variant = o->variant;
      }
      params.score_into = o->score_into;
      params.distributed = dist;
      FoldProgress progress(o->quiet);
      nets::CrossValidationResult r = nets::CrossValidate(params, images, &progress);
      if (dist.rank != 0) return;
      per_image = std::move(r.per_image);
      out = nets::CrossValidationSummaryJson(r, o->split, params.score_into.empty() ? params.work : params.score_into);
      if (r.folds_completed < o->folds && !o->quiet) {
        std::fprintf(stderr, "%d of %d folds done; run the same command again%s to continue\n", r.folds_completed,
                     o->folds, o->rescore ? " without --rescore" : "");
      }
    }
    if (!o->per_image.empty()) WriteTextFileAtomic(o->per_image, nets::PerImageCsv(per_image));
    if (!o->misses.empty()) {
      const nlohmann::json classes = nets::WriteMissFiles(o->misses, per_image, images, o->misses_count);
      if (!out.contains("misses")) out["misses"] = classes;
    }
    if (o->json) return PrintJson(out);
    std::printf("%s", nets::FormatEvaluationSummary(out, o->variant).c_str());
  });
}

}  // namespace graspkit::cli

#endif  // GRASPKIT_HAS_NETS
