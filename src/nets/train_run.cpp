#include "graspkit/nets/train_run.h"

#include <nlohmann/json.hpp>

#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/train_log.h"

namespace graspkit::nets {

TrainRunResult RunTraining(const TrainRunParams& p, TrainRunObserver* observer) {
  TrainRunObserver none;
  TrainRunObserver& obs = observer ? *observer : none;
  const ModelConfig& model = p.recipe.model;
  std::vector<LabeledImage> images =
      LoadCornellImages(p.data, [&obs](const std::string& dir, std::size_t n) { obs.OnFolderLoaded(dir, n); });
  const bool stage2 = model.segmentation_channels > 0 || model.center_channels > 0;
  TrainRunResult r;
  r.masks = AttachObjectMasks(images, stage2 ? ParseObjectMaskSource(p.masks) : ObjectMaskSource::kNone);
  if (stage2) obs.OnObjectMasks(r.masks);
  const TrainMonitorSplit sets =
      SplitForTraining(images, p.val_fraction, p.split, p.recipe.train.seed, p.monitor_images);
  r.train_images = sets.train.size();
  r.monitor_set = sets.monitor_name;
  obs.OnTrainingStart(sets, model);
  r.train = TrainDetector(model, p.recipe.train, sets.train, sets.monitor, {p.out, p.resume}, &obs, p.distributed);
  obs.OnTrainingEnd(r.train);
  r.exported = p.distributed.rank == 0 && !p.export_path.empty() && r.train.finished && !r.train.interrupted;
  if (r.exported) ExportModel(p.out, p.export_path, true);
  return r;
}

nlohmann::json TrainRunJson(const TrainRunResult& r, const TrainRunParams& p) {
  nlohmann::json j = TrainResultJson(r.train);
  j["checkpoint"] = p.out.string();
  j["exported"] = r.exported ? nlohmann::json(p.export_path.string()) : nlohmann::json(nullptr);
  j["train_images"] = r.train_images;
  j["object_masks"] = {{"from_file", r.masks.from_file}, {"from_colour", r.masks.from_colour},
                       {"from_depth", r.masks.from_depth}, {"without", r.masks.without}};
  j["monitor_set"] = r.monitor_set;
  return j;
}

std::string FormatTrainRun(const TrainRunResult& r, const TrainRunParams& p) {
  std::string text = FormatTrainResult(r.train, p.out.string());
  if (r.exported) text += "model exported to " + p.export_path.string() + "\n";
  return text;
}

}  // namespace graspkit::nets
