// graspkit eval: top-1 accuracy of a model on folders; in the lab also k-fold cross-validation and
// its levers (graspkit/pipeline/evaluation_run.h). Here: flags → parameters, progress, printing.
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "graspkit/nets/distributed.h"
#include "graspkit/nets/inference_detector.h"
#include "graspkit/pipeline/evaluation_run.h"
#include "nets_flags.h"

namespace graspkit::cli {
namespace {

// Progress on stderr: folders, masks, the model, each image (on a terminal) and each fold.
class EvalProgress : public EvaluationRunObserver {
 public:
  explicit EvalProgress(bool quiet) : quiet_(quiet), tty_(!quiet && isatty(fileno(stderr))), train_("", "", "val", quiet) {}
  void CloseLine() const {  // after the scored images' counter
    if (scored_ && tty_) std::fprintf(stderr, "\n");
  }
  void OnFolderLoaded(const std::string& dir, std::size_t n) override { train_.OnFolderLoaded(dir, n); }
  void OnObjectMasks(bool extra, const nets::ObjectMaskCounts& m) override {
    if (quiet_) return;
    std::fprintf(stderr, "object masks%s: %d from files, %d colour, %d from depth, %d images without\n",
                 extra ? " (--train-extra)" : "", m.from_file, m.from_colour, m.from_depth, m.without);
  }
  void OnModel(const std::string& description) override {
    if (!quiet_) std::fprintf(stderr, "%s\n", description.c_str());
    scored_ = true;
  }
  void OnImageScored(int done, int total) override {
    if (tty_) std::fprintf(stderr, "\r  %d/%d", done, total);
  }
  void OnFoldTraining(int fold, int folds, std::size_t train_images, std::size_t test_images) override {
    if (!quiet_) std::fprintf(stderr, "fold %d/%d: training on %zu images, testing on %zu\n", fold + 1, folds, train_images, test_images);
  }
  nets::TrainObserver* FoldTrainObserver(int) override { return &train_; }
  void OnFoldRescoring(int fold, int folds, const std::filesystem::path& checkpoint) override {
    if (!quiet_) std::fprintf(stderr, "fold %d/%d: scoring %s again\n", fold + 1, folds, checkpoint.c_str());
  }

 private:
  bool quiet_, tty_, scored_ = false;
  Progress train_;
};

struct Opts {
  EvaluationRunParams run;  // the flags that are RunEvaluation's parameters as they are
  nets::DetectorOptions detector;
  InferenceFlags inference;
  bool json = false, quiet = false;
  ModelFlags model;
  TrainFlags train;
};

// The lab's protocol flags (k-fold training and scoring, the levers).
void AddLabOptions(CLI::App* cmd, Opts& o) {
  auto* folds = cmd->add_option("--folds", o.run.folds, "k-fold cross-validation: train on k-1 folds, test the other")
                    ->check(IntRange(2, 20))
                    ->excludes("--model");
  cmd->add_option("--train-extra", o.run.train_extra, "With --folds: folders added to every fold's training set, never tested")
      ->needs(folds);
  cmd->add_option("--split", o.run.split, "Folds by image (seeded ids) or object (contiguous id blocks)")
      ->check(CLI::IsMember({"image", "object"}));
  cmd->add_option("--work", o.run.work, "Folder for fold checkpoints and results (default folds-SPLIT-K); rerun to resume");
  auto* rescore = cmd->add_flag("--rescore", o.run.rescore, "With --folds: score the finished folds again, per image");
  cmd->add_option("--score-into", o.run.score_into,
                  "With --folds and a lever (--variant, --tta, --zoom, --accurate): score the finished folds of --work "
                  "with it into this work folder, for compare; trains nothing")
      ->needs(folds)
      ->excludes(rescore);
  for (CLI::Option* lever : o.inference.AddLevers(cmd)) lever->excludes(rescore);
  cmd->add_option("--misses-count", o.run.misses_count, "Misses on the contact sheet (1 to 1000)")->check(IntRange(1, 1000));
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
  cmd->add_option("--data", o->run.data, "Cornell folders (full frames and flat crop folders)")->required();
  cmd->add_option("--model", o->run.model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped model)");
  o->inference.AddAccurate(cmd);
  auto* variant =
      cmd->add_option("--variant", o->run.variant,
                      lab ? "Scored grasp: stage1, selected, fused (default) or refined (folds: top-1 unless given)"
                          : "Scored grasp: fused (the best on an object, angle fused with its box; default) or refined")
          ->check(lab ? CLI::IsMember({"stage1", "selected", "fused", "refined"}) : CLI::IsMember({"fused", "refined"}));
  cmd->add_option("--per-image", o->run.per_image_csv, "Also write each image's score here (CSV)");
  cmd->add_option("--misses", o->run.misses_dir, "Write misses.csv and misses.png (the worst misses) into this folder");
  cmd->add_option(lab ? "--eval-threads" : "--threads", o->detector.threads, "Threads (1 to 256)")
      ->check(Threads());
  cmd->add_option(lab ? "--eval-device" : "--device", o->detector.device, "cpu, cuda or cuda:N");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  if (lab) AddLabOptions(cmd, *o);
  cmd->callback([o, variant] {
    o->run.inference = o->inference.Build(o->detector);
    o->run.variant_given = variant->count() > 0;
    o->run.Validate();
    const bool folds = o->run.folds != 0;
    // k-fold training launched by torchrun or srun: each fold trains data-parallel; rank 0 reports.
    o->run.distributed = folds ? nets::DistributedEnvFromProcess() : nets::DistributedEnv{};
    if (o->run.distributed.rank != 0) o->quiet = true;
    // One checkpoint is scored as it is: architecture and training flags would be ignored.
    const std::string model = o->run.model.empty() ? "the default model" : "the model " + o->run.model;
    if (!folds && !o->model.Given().empty()) {
      throw UsageError(o->model.Given() + ": " + model + " fixes the architecture; architecture flags need --folds");
    }
    if (!folds && !o->train.Given().empty()) {
      throw UsageError(o->train.Given() + ": " + model + " is only scored; training flags need --folds");
    }
    if (!o->run.per_image_csv.empty()) CheckOutputFile(o->run.per_image_csv);
    if (!o->run.misses_dir.empty()) PrepareOutputFolder("--misses", o->run.misses_dir);
    // --rescore only reads a finished work folder: CrossValidate refuses one without protocol.json.
    if (folds && !o->run.work.empty() && !o->run.rescore && o->run.score_into.empty())
      PrepareOutputFolder("--work", o->run.work);
    if (!o->run.score_into.empty()) PrepareOutputFolder("--score-into", o->run.score_into);
    if (folds) {
      o->run.model_config = o->model.Build();
      o->run.train = o->train.Build();
    }
    EvalProgress progress(o->quiet);
    const EvaluationRunResult r = RunEvaluation(o->run, &progress);
    progress.CloseLine();
    if (o->run.distributed.rank != 0) return;
    if (folds && r.folds_completed < o->run.folds && !o->quiet) {
      std::fprintf(stderr, "%d of %d folds done; run the same command again%s to continue\n", r.folds_completed,
                   o->run.folds, o->run.rescore ? " without --rescore" : "");
    }
    PrintReport(o->json, r.summary, nets::FormatEvaluationSummary(r.summary, o->run.variant));
  });
}

}  // namespace graspkit::cli
