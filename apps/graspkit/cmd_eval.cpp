// graspkit eval: top-1 accuracy of a model (nets::Evaluate) or, with --folds, k-fold
// cross-validation (nets::CrossValidate). Here: flags → parameters, progress on stderr, printing;
// with --misses the misses' CSV and contact sheet.
#ifdef GRASPKIT_HAS_NETS
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/miss_class.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/data/splits.h"
#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/cross_validate.h"
#include "graspkit/nets/evaluate.h"
#include "graspkit/nets/fold_file.h"
#include "graspkit/nets/miss_table.h"
#include "graspkit/nets/model_lookup.h"
#include "graspkit/nets/inference_detector.h"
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
    if (!quiet_) {
      std::fprintf(stderr, "fold %d/%d: training on %zu images, testing on %zu\n", fold + 1, folds, train_images,
                   test_images);
    }
  }
  nets::TrainObserver* FoldTrainObserver(int /*fold*/) override { return &train_; }
  void OnFoldRescoring(int fold, int folds, const std::filesystem::path& checkpoint) override {
    if (!quiet_) std::fprintf(stderr, "fold %d/%d: scoring %s again\n", fold + 1, folds, checkpoint.c_str());
  }

 private:
  bool quiet_;
  Progress train_;
};

using FoldImages = std::vector<std::pair<int, std::vector<nets::ScoredImage>>>;  // (fold or -1, its images)

// --misses DIR: misses.csv (every image's class) and misses.png, a contact sheet of the worst
// `count` misses (nets::MissContactSheet).
void WriteMisses(const std::filesystem::path& dir, int count, const FoldImages& folds,
                 const std::vector<LabeledImage>& images) {
  const cv::Mat sheet = nets::MissContactSheet(folds, images, count, "--misses");
  WriteTextFileAtomic(dir / "misses.csv", nets::MissCsv(folds));
  if (!sheet.empty()) WriteImageAtomic(dir / "misses.png", sheet);
}



void PrintTopK(const nlohmann::json& top_k) {
  std::printf("%-10s", "top-k");
  for (double t : kReportedJaccardThresholds) std::printf(" %7s", ("J>" + JaccardThresholdLabel(t)).c_str());
  std::printf("   (near-duplicates counted once)\n");
  for (const auto& [k, table] : top_k.items()) {
    std::printf("%-10s", ("top-" + k).c_str());
    for (double t : kReportedJaccardThresholds) std::printf(" %7.4f", table.at(JaccardThresholdLabel(t)).get<double>());
    std::printf("\n");
  }
}

}  // namespace

void RegisterEval(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval", "Top-1 rectangle-metric accuracy (J > 0.25/0.30/0.35/0.40) and time per image; with --folds, k-fold "
              "cross-validation (trains each fold)");
  struct Opts {
    std::vector<std::string> data, train_extra;
    std::string model_path, split = "image", work, device = "cpu", per_image, variant = "fused", score_into, misses,
        tta = "none";
    int folds = 0, threads = 2, misses_count = 24;
    bool json = false, quiet = false, rescore = false;
    ModelFlags model;
    TrainFlags train;
    ZoomFlags zoom;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--data", o->data, "Cornell folders (full frames and flat crop folders)")->required();
  auto* model_path =
      cmd->add_option("--model", o->model_path, "Checkpoint (default: $GRASPKIT_MODEL or the shipped models/default.pt)");
  auto* folds = cmd->add_option("--folds", o->folds, "k-fold cross-validation: train on k-1 folds, test on the held-out one")
      ->check(IntRange(2, 20));
  model_path->excludes(folds);
  cmd->add_option("--train-extra", o->train_extra,
                  "With --folds: folders added to every fold's training set and never tested (synthetic scenes of "
                  "`graspkit synth`, say); the folds are cut from --data alone")
      ->needs(folds);
  cmd->add_option("--split", o->split, "Folds by image (seeded ids) or object (contiguous id blocks within each data folder)")
      ->check(CLI::IsMember({"image", "object"}));
  cmd->add_option("--work", o->work, "Folder for fold checkpoints and results (default folds-SPLIT-K); rerun to resume");
  cmd->add_option("--eval-threads", o->threads, "Threads for evaluation (1 to 256)")->check(Threads());
  cmd->add_option("--eval-device", o->device, "Device for evaluation");
  cmd->add_option("--per-image", o->per_image,
                  "Also write each image's score here (CSV: fold, folder, name, id, IoU, correct at each J)");
  auto* rescore = cmd->add_flag("--rescore", o->rescore,
                                "With --folds: score the finished folds' checkpoints again and add their per-image "
                                "results to foldK.json (the accuracy must come out the same); trains no fold");
  auto* variant = cmd->add_option(
      "--variant", o->variant,
      "Which grasp of each image is scored: stage1 (the top-ranked), selected (the best on an object's mask), "
      "fused (selected, angle fused with the object box; default), refined (fused, then the object mask's axis and the centre of its chord). "
      "Without stage-2 heads all of them are stage 1's top-1. With --folds only when given (folds score the top-1 "
      "by default)")
      ->check(CLI::IsMember({"stage1", "selected", "fused", "refined"}));
  auto* score_into = cmd->add_option(
      "--score-into", o->score_into,
      "With --folds and a lever (--variant, --tta, --zoom): score the finished folds of "
      "--work with it and write them as a work folder of their own here (pair them with `graspkit compare WORK DIR`); trains nothing");
  score_into->needs(folds);
  score_into->excludes(rescore);
  cmd->add_option("--tta", o->tta,
                  "Test-time augmentation: none or flips (+ the three mirrors, pooled by agreement; 4x the time)")
      ->check(CLI::IsMember({"none", "flips"}))
      ->excludes(rescore);
  o->zoom.Add(cmd);
  o->zoom.zoom->excludes(rescore);
  cmd->add_option("--misses", o->misses,
                  "Write misses.csv (each image's miss class at J > 0.25, top-1 and ground truth, top-k IoU) and "
                  "misses.png (a contact sheet of the worst misses) into this folder; with --folds from the fold "
                  "files (add --rescore for folds scored before miss classes were kept)");
  cmd->add_option("--misses-count", o->misses_count, "Misses on the contact sheet (1 to 1000)")->check(IntRange(1, 1000));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  o->model.Add(cmd);
  o->train.Add(cmd);
  cmd->callback([o, rescore, variant, score_into] {
    // How every checkpoint here is run; the zoom flags first: their one-line error before any other.
    nets::InferenceOptions inference;
    inference.zoom = o->zoom.Build();
    inference.detector = Options(o->device, o->threads);
    inference.tta = nets::ParseTtaMode(o->tta);
    if (o->rescore && o->folds == 0) throw UsageError(rescore->get_name() + " needs --folds");
    if (!o->score_into.empty() && variant->count() == 0 && o->tta == "none" &&
        o->zoom.mode == "none") {
      throw UsageError(score_into->get_name() + " needs --variant, --tta or --zoom");
    }
    // Without --folds a checkpoint is scored as it is: architecture and training flags would be
    // ignored, so they are refused.
    if (o->folds == 0) {
      const std::string model = o->model_path.empty() ? "the default model" : "the model " + o->model_path;
      if (o->model.any()) {
        throw UsageError(o->model.Given() + ": " + model + " fixes the architecture; architecture flags need --folds");
      }
      if (o->train.any()) {
        throw UsageError(o->train.Given() + ": " + model + " is only scored; training flags need --folds");
      }
    }
    if (!o->per_image.empty()) CheckOutputFile(o->per_image);
    if (!o->misses.empty()) PrepareOutputFolder("--misses", o->misses);
    // --rescore only reads a finished work folder: CrossValidate refuses one without protocol.json.
    if (o->folds != 0 && !o->work.empty() && !o->rescore && o->score_into.empty()) PrepareOutputFolder("--work", o->work);
    if (!o->score_into.empty()) PrepareOutputFolder("--score-into", o->score_into);
    // Evaluating one model streams the pixels (memory bounded by one image); folds train on them.
    std::vector<LabeledImage> images = nets::LoadCornellImages(
        o->data, LoadedPrinter(o->quiet), o->folds == 0 ? nets::ImagePixels::kStreamed : nets::ImagePixels::kDecoded);
    std::vector<LabeledImage> train_extra;
    if (!o->train_extra.empty()) {
      // Only their counts matter when nothing trains (--rescore, --score-into): no pixels then.
      const bool trains = !o->rescore && o->score_into.empty();
      train_extra = nets::LoadCornellImages(o->train_extra, LoadedPrinter(o->quiet),
                                            trains ? nets::ImagePixels::kDecoded : nets::ImagePixels::kStreamed);
    }
    // One model is loaded once, here; folds train the configuration of the flags.
    std::filesystem::path path;
    std::unique_ptr<nets::GraspDetector> detector;
    if (o->folds == 0) {
      path = nets::ResolveModelPath(o->model_path);
      detector = nets::CreateInferenceDetector(path, inference);
    }
    const nets::ModelConfig model_config = detector ? detector->config() : o->model.Build();
    {
      // The folds train the stage-2 heads, where the model has them, on the masks found beside the
      // images or fitted to their depth (as `train --masks auto`); scoring measures the
      // segmentation branch against the same masks.
      const nets::ModelConfig& m = model_config;
      if (m.segmentation_channels > 0 || m.center_channels > 0) {
        for (std::vector<LabeledImage>* set : {&images, &train_extra}) {
          if (set->empty() || (set == &train_extra && (o->rescore || !o->score_into.empty()))) continue;
          const nets::ObjectMaskCounts masks = nets::AttachObjectMasks(*set, nets::ObjectMaskSource::kAuto);
          if (!o->quiet) {
            std::fprintf(stderr, "object masks%s: %d from files, %d colour, %d from depth, %d images without\n",
                         set == &images ? "" : " (--train-extra)", masks.from_file, masks.from_colour,
                         masks.from_depth, masks.without);
          }
        }
      }
    }
    nlohmann::json out;
    std::vector<std::pair<int, std::vector<nets::ScoredImage>>> per_image;  // (fold or -1, its images)
    if (o->folds == 0) {
      if (!o->quiet) std::fprintf(stderr, "%s\n", detector->Describe().c_str());
      PipelineParams selection;
      selection.variant = ParseGraspVariant(o->variant);
      const nets::EvaluationResult r = nets::Evaluate(
          *detector, images,
          [&](int done, int total) {
            if (!o->quiet && isatty(fileno(stderr))) std::fprintf(stderr, "\r  %d/%d", done, total);
          },
          MakeGraspChooser(selection, detector->config()));
      if (!o->quiet && isatty(fileno(stderr))) std::fprintf(stderr, "\n");
      out = nets::EvaluationSummaryJson(r, path);
      out["variant"] = o->variant;
      if (o->tta != "none") out["tta"] = o->tta;
      if (o->zoom.mode != "none") out["zoom"] = {{"mode", o->zoom.mode}};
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
      params.work = o->work.empty() ? std::filesystem::path("folds-" + o->split + "-" + std::to_string(o->folds))
                                    : std::filesystem::path(o->work);
      params.eval = inference.detector;
      params.tta = inference.tta;
      params.zoom = inference.zoom;
      params.rescore = o->rescore;
      params.train_extra = std::move(train_extra);
      params.collect_per_image = !o->per_image.empty() || !o->misses.empty();
      if (variant->count() > 0) {
        PipelineParams selection;
        selection.variant = ParseGraspVariant(o->variant);
        params.choose = MakeGraspChooser(selection, params.model);
        params.variant = o->variant;
      }
      params.score_into = o->score_into;
      FoldProgress progress(o->quiet);
      nets::CrossValidationResult r = nets::CrossValidate(params, images, &progress);
      per_image = std::move(r.per_image);
      out = nets::CrossValidationSummaryJson(r, o->split, params.score_into.empty() ? params.work : params.score_into);
      if (r.folds_completed < o->folds && !o->quiet) {
        std::fprintf(stderr, "%d of %d folds done; run the same command again%s to continue\n", r.folds_completed,
                     o->folds, o->rescore ? " without --rescore" : "");
      }
    }
    if (!o->per_image.empty()) WriteTextFileAtomic(o->per_image, nets::PerImageCsv(per_image));
    if (!o->misses.empty()) {
      WriteMisses(o->misses, o->misses_count, per_image, images);
      if (!out.contains("misses")) {
        std::vector<nets::ScoredImage> all;
        for (const auto& [fold, scores] : per_image) all.insert(all.end(), scores.begin(), scores.end());
        out["misses"] = nets::MissCountsToJson(nets::TabulateMisses(all, "--misses").all);
      }
    }
    if (o->json) {
      PrintJson(out);
      return;
    }
    std::printf("images %d, split %s, folds %d\n", out.at("images").get<int>(), out.at("split").get<std::string>().c_str(),
                out.at("folds").get<int>());
    PrintAccuracyTable(out.at("accuracy").get<std::map<std::string, double>>());
    if (out.contains("top_k")) PrintTopK(out.at("top_k"));
    if (out.contains("misses")) {
      std::printf("at J > 0.25:");
      for (MissClass c : kMissClasses) {
        const int n = out.at("misses").value(ToString(c), 0);
        if (n > 0) std::printf(" %s %d", ToString(c).c_str(), n);
      }
      std::printf("\n");
    }
    if (out.contains("mask_iou")) {
      std::printf("segmentation: mask IoU %.3f mean over %d images with object masks\n",
                  out.at("mask_iou").at("mean").get<double>(), out.at("mask_iou").at("images").get<int>());
    }
    if (out.contains("object_boxes")) {
      const nlohmann::json& b = out.at("object_boxes");
      std::printf("object boxes: %d of %d found at rotated IoU > 0.5 (recall %.3f), %d of %d right (precision "
                  "%.3f), best IoU %.3f mean, found ones' angle %.1f deg median\n",
                  b.at("found").get<int>(), b.at("objects").get<int>(), b.at("recall").get<double>(),
                  b.at("right").get<int>(), b.at("predicted").get<int>(), b.at("precision").get<double>(),
                  b.at("mean_best_iou").get<double>(), b.at("median_angle_error_deg").get<double>());
    }
    if (out.contains("angle_error_deg")) {
      const nlohmann::json& a = out.at("angle_error_deg");
      std::printf("variant %s: angle error of the scored grasp %.2f deg mean, %.2f deg p95 (%d images)\n",
                  o->variant.c_str(), a.at("mean").get<double>(), a.at("p95").get<double>(), a.at("images").get<int>());
    }
    std::printf("model %.1f ms/image, end to end %.1f ms/image\n", out.at("model_ms_per_image").get<double>(),
                out.at("ms_per_image").get<double>());
  });
}

}  // namespace graspkit::cli

#endif  // GRASPKIT_HAS_NETS
