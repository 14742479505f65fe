#include "graspkit/pipeline/evaluation_run.h"

#include <memory>
#include <utility>

#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/data/splits.h"
#include "graspkit/nets/fold_file.h"
#include "graspkit/nets/inference_detector.h"
#include "graspkit/nets/miss_table.h"
#include "graspkit/nets/model_lookup.h"
#include "graspkit/pipeline/grasp_pipeline.h"

namespace graspkit {

using nets::LabeledImage;

void EvaluationRunParams::Validate() const {
  GRASPKIT_CHECK_ARG(!rescore || folds != 0, "--rescore needs --folds");
  const bool lever =
      variant_given || inference.tta != nets::TtaMode::kNone || inference.zoom.mode != nets::ZoomMode::kNone;
  GRASPKIT_CHECK_ARG(score_into.empty() || lever,
                     "--score-into needs --variant, --tta, --zoom or --accurate");
}

EvaluationRunResult RunEvaluation(const EvaluationRunParams& p, EvaluationRunObserver* observer) {
  p.Validate();
  EvaluationRunObserver none;
  EvaluationRunObserver& obs = observer ? *observer : none;
  const bool folds = p.folds != 0;
  const bool trains = folds && !p.rescore && p.score_into.empty();
  const nets::FolderLoaded loaded = [&obs](const std::string& dir, std::size_t n) { obs.OnFolderLoaded(dir, n); };
  // Scoring streams the pixels (memory bounded by one image); training decodes them.
  std::vector<LabeledImage> images =
      nets::LoadCornellImages(p.data, loaded, folds ? nets::ImagePixels::kDecoded : nets::ImagePixels::kStreamed);
  std::vector<LabeledImage> train_extra;
  if (!p.train_extra.empty()) {
    train_extra = nets::LoadCornellImages(p.train_extra, loaded,
                                          trains ? nets::ImagePixels::kDecoded : nets::ImagePixels::kStreamed);
  }
  std::filesystem::path path;
  std::unique_ptr<nets::GraspDetector> detector;
  if (!folds) {
    path = nets::ResolveModelPath(p.model);
    detector = nets::CreateInferenceDetector(path, p.inference);
  }
  const nets::ModelConfig model_config = detector ? detector->config() : p.model_config;
  // The stage-2 heads train and are scored on the masks beside the images or fitted to their depth.
  if (model_config.segmentation_channels > 0 || model_config.center_channels > 0) {
    for (std::vector<LabeledImage>* set : {&images, &train_extra}) {
      if (set->empty() || (set == &train_extra && !trains)) continue;
      obs.OnObjectMasks(set == &train_extra, nets::AttachObjectMasks(*set, nets::ObjectMaskSource::kAuto));
    }
  }
  PipelineParams selection;
  selection.variant = ParseGraspVariant(p.variant);
  EvaluationRunResult out;
  std::vector<std::pair<int, std::vector<nets::ScoredImage>>> per_image;  // (fold or -1, its images)
  if (!folds) {
    obs.OnModel(detector->Describe());
    const nets::EvaluationResult r =
        nets::Evaluate(*detector, images, [&obs](int done, int total) { obs.OnImageScored(done, total); },
                       MakeGraspChooser(selection, detector->config()));
    out.summary = nets::EvaluationSummaryJson(r, path);
    out.summary["variant"] = p.variant;
    out.summary["inference"] = nets::ScoredVariantName(p.variant, p.inference);
    if (r.mask_iou.images > 0) out.summary["mask_iou"] = nets::MaskIouJson(r);
    if (r.object_boxes.images > 0) out.summary["object_boxes"] = nets::ObjectBoxJson(r);
    per_image.emplace_back(-1, nets::ToScoredImages(r));
  } else {
    nets::CrossValidationParams cv;
    cv.model = model_config;
    cv.train = p.train;
    nets::CheckInitWeights(cv.model, cv.train);
    nets::CheckBackboneWeights(cv.model, cv.train);
    cv.folds = p.folds;
    cv.split = ParseSplitKind(p.split);
    cv.work = p.work.empty() ? std::filesystem::path("folds-" + p.split + "-" + std::to_string(p.folds)) : p.work;
    cv.eval = p.inference.detector;
    cv.tta = p.inference.tta;
    cv.zoom = p.inference.zoom;
    cv.rescore = p.rescore;
    cv.train_extra = std::move(train_extra);
    cv.collect_per_image = !p.per_image_csv.empty() || !p.misses_dir.empty();
    if (p.variant_given) {
      cv.choose = MakeGraspChooser(selection, cv.model);
      cv.variant = p.variant;
    }
    cv.score_into = p.score_into;
    cv.distributed = p.distributed;
    nets::CrossValidationResult r = nets::CrossValidate(cv, images, &obs);
    if (p.distributed.rank != 0) return out;  // rank 0 reports and writes
    per_image = std::move(r.per_image);
    out.folds_completed = r.folds_completed;
    out.summary = nets::CrossValidationSummaryJson(r, p.split, cv.score_into.empty() ? cv.work : cv.score_into);
  }
  if (!p.per_image_csv.empty()) WriteFileAtomic(p.per_image_csv, nets::PerImageCsv(per_image));
  if (!p.misses_dir.empty()) {
    const nlohmann::json classes = nets::WriteMissFiles(p.misses_dir, per_image, images, p.misses_count);
    if (!out.summary.contains("misses")) out.summary["misses"] = classes;
  }
  return out;
}

}  // namespace graspkit
