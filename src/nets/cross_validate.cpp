#include "graspkit/nets/cross_validate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <set>
#include <system_error>

#include "graspkit/core/error.h"
#include "graspkit/core/miss_class.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/core/text.h"
#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/miss_table.h"

namespace graspkit::nets {

namespace fs = std::filesystem;

namespace {

DataError NoPerImageScores(const fs::path& fold_file) {
  return DataError(fold_file.string() +
                   " has no per-image scores (written before they were kept): add --rescore to score its checkpoint "
                   "again");
}

// Scores a finished fold's checkpoint again and adds its per-image scores to `result` (written
// back): the same accuracy must come out, or the two do not belong together and nothing is written.
void Rescore(const CrossValidationParams& params, const std::vector<LabeledImage>& test, int f,
             const fs::path& result_file, const fs::path& ckpt, nlohmann::json& result) {
  auto detector = CreateInferenceDetector(ckpt, params.inference());
  const EvaluationResult r = Evaluate(*detector, test);
  const nlohmann::json again = r.overall.AccuracyTable();
  const int stored_images = result.at("images").get<int>();
  if (stored_images != r.overall.images()) {
    throw DataError(internal::Concat("--rescore: fold ", f, " now has ", r.overall.images(),
                                     " test images with labels, ", result_file.string(), " scored ", stored_images,
                                     ": not the same data"));
  }
  for (const auto& [j, a] : again.items()) {
    const double stored = result.at("accuracy").value(j, -1.0);
    if (std::abs(stored - a.get<double>()) > 1e-9) {
      throw DataError(internal::Concat("--rescore: ", ckpt.string(), " scores ", a.get<double>(), " at J > ", j,
                                       " where ", result_file.string(), " says ", stored,
                                       ": it does not reproduce the stored scores (another model, or another "
                                       "--eval-device)"));
    }
  }
  result["per_image"] = PerImageJson(ToScoredImages(r));
  result["top_k"] = TopKJson(r);
  WriteFoldResult(result_file, result);
}

}  // namespace

nlohmann::json AngleErrorJson(const EvaluationResult& r) {
  return {{"mean", r.angle_error.mean_deg}, {"p95", r.angle_error.p95_deg}, {"images", r.angle_error.images}};
}

nlohmann::json MaskIouJson(const EvaluationResult& r) { return {{"mean", r.mask_iou.mean}, {"images", r.mask_iou.images}}; }

nlohmann::json ObjectBoxJson(const EvaluationResult& r) {
  const ObjectBoxSummary& b = r.object_boxes;
  return {{"images", b.images},
          {"objects", b.objects},
          {"found", b.found},
          {"predicted", b.predicted},
          {"right", b.right},
          {"recall", b.objects > 0 ? static_cast<double>(b.found) / b.objects : 0.0},
          {"precision", b.predicted > 0 ? static_cast<double>(b.right) / b.predicted : 0.0},
          {"mean_best_iou", b.mean_best_iou},
          {"median_angle_error_deg", b.median_angle_error_deg}};
}

nlohmann::json TopKJson(const EvaluationResult& r) {
  nlohmann::json out = nlohmann::json::object();
  for (size_t k = 0; k < kReportedTopK.size(); ++k) out[std::to_string(kReportedTopK[k])] = r.top_k[k].AccuracyTable();
  return out;
}

nlohmann::json MissCountsJson(const EvaluationResult& r) {
  MissCounts counts;
  for (const ImageScore& s : r.per_image) ++counts[s.miss];
  return MissCountsToJson(counts);
}

namespace {

// A fold's result from its evaluation (training time given by the caller).
nlohmann::json FoldResultJson(int f, const EvaluationResult& r, double train_wall_s, const std::string& variant) {
  nlohmann::json result = {{"fold", f},
                           {"images", r.overall.images()},
                           {"accuracy", r.overall.AccuracyTable()},
                           {"model_ms_per_image", r.model_ms_per_image},
                           {"ms_per_image", r.ms_per_image},
                           {"train_wall_s", train_wall_s},
                           {"per_folder", PerFolderJson(r)},
                           {"per_image", PerImageJson(ToScoredImages(r))},
                           {"angle_error_deg", AngleErrorJson(r)},
                           {"top_k", TopKJson(r)}};
  if (r.mask_iou.images > 0) result["mask_iou"] = MaskIouJson(r);
  if (r.object_boxes.images > 0) result["object_boxes"] = ObjectBoxJson(r);
  if (!variant.empty()) result["variant"] = variant;
  return result;
}

}  // namespace

void CrossValidationParams::Validate() const {
  GRASPKIT_CHECK_ARG(folds >= 2 && folds <= 20, "folds must be in [2, 20], got ", folds);
  GRASPKIT_CHECK_ARG(!work.empty(), "cross-validation needs a work folder, got an empty path");
  GRASPKIT_CHECK_ARG(eval.threads >= 1, "evaluation threads must be >= 1, got ", eval.threads);
  GRASPKIT_CHECK_ARG(score_into.empty() || static_cast<bool>(choose) ||
                         tta != TtaMode::kNone || zoom.mode != ZoomMode::kNone,
                     "score_into needs something to score differently: a grasp chooser (a variant), "
                     "test-time augmentation or zoom");
  GRASPKIT_CHECK_ARG(score_into.empty() || !rescore, "score_into and rescore exclude each other");
  GRASPKIT_CHECK_ARG(!rescore || tta == TtaMode::kNone,
                     "rescore reproduces the stored scores: it takes no test-time augmentation (use score_into)");
  GRASPKIT_CHECK_ARG(!rescore || zoom.mode == ZoomMode::kNone,
                     "rescore reproduces the stored scores: it takes no zoom (use score_into)");
  zoom.Validate();
  model.Validate();
  train.Validate();
}

nlohmann::json PerFolderJson(const EvaluationResult& r) {
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [group, acc] : r.per_group) per[group] = {{"images", acc.images()}, {"accuracy", acc.AccuracyTable()}};
  return per;
}

std::vector<ScoredImage> ToScoredImages(const EvaluationResult& r) {
  std::vector<ScoredImage> out;
  for (const ImageScore& s : r.per_image) {
    ScoredImage o{s.group, s.name, s.id, s.iou};
    o.miss = s.miss;
    o.top1 = s.top1;
    o.ground_truth = s.reference;
    o.top_k_iou = s.top_k_iou;
    out.push_back(std::move(o));
  }
  return out;
}

nlohmann::json FoldProtocol(const std::vector<LabeledImage>& images, const ModelConfig& model,
                            const TrainConfig& train, SplitKind split, const std::vector<Fold>& folds,
                            const std::vector<LabeledImage>& train_extra) {
  std::map<std::string, int> per_group, extra_per_group;
  for (const LabeledImage& im : images) ++per_group[im.group];
  for (const LabeledImage& im : train_extra) ++extra_per_group[im.group];
  nlohmann::json t = ToJson(train);
  for (const char* key : {"max_minutes", "threads", "device", "checkpoint_every_iters", "monitor_every_epochs"}) {
    t.erase(key);
  }
  // Keys added since a work folder was written match it while they keep the value their absence
  // means (CheckFoldProtocol drops them on both sides).
  EraseAbsentDefaultsOfTrain(t);
  nlohmann::json m = ToJson(model);
  EraseAbsentDefaultsOfModel(m);
  nlohmann::json test_ids = nlohmann::json::array();
  for (const Fold& f : folds) test_ids.push_back(f.test);
  nlohmann::json protocol = {{"data", per_group},       {"model", m}, {"train", t},
                             {"split", ToString(split)}, {"folds", folds.size()},  {"test_ids", test_ids}};
  // Absent when empty, so that work folders written before the key existed still match.
  if (!extra_per_group.empty()) protocol["train_extra"] = extra_per_group;
  return protocol;
}

namespace {

// The pooled accuracies and times: image-weighted means of the folds' (after Pool).
void Finish(CrossValidationResult& out, const std::map<std::string, double>& correct, double model_ms, double ms) {
  for (const auto& [j, c] : correct) out.accuracy[j] = out.images ? c / out.images : 0.0;
  out.model_ms_per_image = out.images ? model_ms / out.images : 0.0;
  out.ms_per_image = out.images ? ms / out.images : 0.0;
  // Top-k, pooled like the accuracy, when every finished fold has it (older fold files do not).
  const bool all_top_k = !out.per_fold.empty() && std::all_of(out.per_fold.begin(), out.per_fold.end(),
                                                               [](const nlohmann::json& f) { return f.contains("top_k"); });
  if (all_top_k && out.images > 0) {
    std::map<std::string, std::map<std::string, double>> top_k;
    for (const nlohmann::json& f : out.per_fold) {
      const int n = f.at("images").get<int>();
      for (const auto& [k, table] : f.at("top_k").items()) {
        for (const auto& [j, a] : table.items()) top_k[k][j] += a.get<double>() * n / out.images;
      }
    }
    out.top_k = top_k;
  }
}

// Adds one finished fold's result to `out` (its per-image list too, with collect_per_image):
// foldK.json keeps the per-image scores, the summary does not.
void Pool(CrossValidationResult& out, std::map<std::string, double>& correct, double& model_ms, double& ms,
          nlohmann::json result, bool collect_per_image, int f, const fs::path& result_file) {
  if (collect_per_image) out.per_image.emplace_back(f, ReadPerImage(result.at("per_image"), result_file.string()));
  result.erase("per_image");  // in foldK.json and the per-image list, not in the summary
  const int n = result.at("images").get<int>();
  out.images += n;
  for (const auto& [j, a] : result.at("accuracy").items()) correct[j] += a.get<double>() * n;
  model_ms += result.at("model_ms_per_image").get<double>() * n;
  ms += result.at("ms_per_image").get<double>() * n;
  out.train_wall_s += result.at("train_wall_s").get<double>();
  out.per_fold.push_back(std::move(result));
  ++out.folds_completed;
}

CrossValidationResult ScoreInto(const CrossValidationParams& params, const std::vector<LabeledImage>& images,
                                CrossValidationObserver* observer) {
  const fs::path& work = params.work;
  const fs::path& into = params.score_into;
  std::error_code ec;
  if (!fs::is_regular_file(ProtocolPath(work), ec)) {
    throw DataError("--score-into: " + work.string() + " has no protocol.json: not a work folder of finished folds");
  }
  GRASPKIT_CHECK_DATA(fs::weakly_canonical(work, ec) != fs::weakly_canonical(into, ec), "--score-into: ",
                      into.string(), " is the work folder itself; give another folder");
  const std::vector<Fold> folds =
      MakeFolds(ImageIds(images), params.folds, params.split, params.train.seed, ImageGroups(images));
  const nlohmann::json protocol =
      FoldProtocol(images, params.model, params.train, params.split, folds, params.train_extra);
  CheckFoldProtocol(work, protocol);  // the folds of `work` are these images' folds
  nlohmann::json scored_protocol = protocol;
  scored_protocol["variant"] = params.scored_variant();
  fs::create_directories(into);
  CheckFoldProtocol(into, scored_protocol);
  CrossValidationResult out;
  out.folds = params.folds;
  std::map<std::string, double> correct;
  double model_ms = 0, ms = 0;
  const int k = static_cast<int>(folds.size());
  for (int f = 0; f < k; ++f) {
    const fs::path source = FoldResultPath(work, f), ckpt = FoldCheckpointPath(work, f);
    if (!FoldResultExists(source)) continue;
    const nlohmann::json trained = ReadFoldResult(source);
    // A fold scored by an earlier call (the same protocol and variant, checked above) is kept: a
    // rerun scores only the folds finished since, as a training rerun trains only the missing ones.
    if (FoldResultExists(FoldResultPath(into, f))) {
      nlohmann::json done = ReadFoldResult(FoldResultPath(into, f));
      Pool(out, correct, model_ms, ms, std::move(done), params.collect_per_image, f, FoldResultPath(into, f));
      continue;
    }
    if (!fs::is_regular_file(ckpt, ec)) {
      throw DataError("--score-into: " + ckpt.string() + " is missing (fold " + std::to_string(f) + "'s checkpoint)");
    }
    if (observer) observer->OnFoldRescoring(f, k, ckpt);
    auto detector = CreateInferenceDetector(ckpt, params.inference());
    const EvaluationResult r = Evaluate(*detector, SubsetImages(images, folds[f].test), {}, params.choose);
    const nlohmann::json result = FoldResultJson(f, r, trained.at("train_wall_s").get<double>(), params.scored_variant());
    WriteFoldResult(FoldResultPath(into, f), result);
    Pool(out, correct, model_ms, ms, result, params.collect_per_image, f, FoldResultPath(into, f));
  }
  GRASPKIT_CHECK_DATA(out.folds_completed > 0, "--score-into: ", work.string(), " has no finished fold to score");
  Finish(out, correct, model_ms, ms);
  return out;
}

}  // namespace

CrossValidationResult CrossValidate(const CrossValidationParams& params, const std::vector<LabeledImage>& images,
                                    CrossValidationObserver* observer) {
  params.Validate();
  const fs::path& work = params.work;
  std::error_code ec;
  if (!params.score_into.empty()) return ScoreInto(params, images, observer);
  if (params.rescore && !fs::is_regular_file(ProtocolPath(work), ec)) {
    throw DataError("--rescore: " + work.string() + " has no protocol.json: not a work folder of finished folds");
  }
  // A training-only image sharing an id with a scored one would train on a held-out scene (the
  // crops of a frame share its id): refused before anything is written.
  std::set<int> ids;
  for (const LabeledImage& im : images) ids.insert(im.id);
  for (const LabeledImage& im : params.train_extra) {
    GRASPKIT_CHECK_DATA(!ids.count(im.id), "--train-extra image ", im.group, "/", im.name, " shares id ", im.id,
                        " with a --data image: its scene would be trained on and tested");
  }
  const DistributedEnv& dist = params.distributed;
  const bool writer = dist.rank == 0;  // data-parallel: rank 0 alone writes the work folder
  if (writer) fs::create_directories(work);
  const std::vector<Fold> folds =
      MakeFolds(ImageIds(images), params.folds, params.split, params.train.seed, ImageGroups(images));
  // The other ranks' options and data are checked against rank 0's when each fold's training starts.
  if (writer) {
    CheckFoldProtocol(work, FoldProtocol(images, params.model, params.train, params.split, folds, params.train_extra));
  }
  const int k = static_cast<int>(folds.size());
  // The finished folds, each read once and before any training: a corrupt one, or (for the
  // per-image list) one without per-image scores, stops the run before it spends an hour.
  std::vector<std::optional<nlohmann::json>> finished(k);
  for (int f = 0; f < k; ++f) {
    const fs::path file = FoldResultPath(work, f);
    if (!FoldResultExists(file)) continue;
    finished[f] = ReadFoldResult(file);
    if (params.collect_per_image && !params.rescore && !finished[f]->contains("per_image")) {
      throw NoPerImageScores(file);
    }
    // Folds scored with another lever (a variant, mirrors, zoom, ...) must not be pooled with
    // these: that comparison is what --score-into is for.
    const std::string scored = finished[f]->value("variant", std::string());
    const std::string wanted = params.scored_variant();
    GRASPKIT_CHECK_DATA(params.rescore || scored == wanted, file.string(), " was scored as \"",
                        scored.empty() ? "stage1" : scored, "\", this run scores \"",
                        wanted.empty() ? "stage1" : wanted,
                        "\": give the same levers, or score the finished folds into a folder of their own "
                        "(--score-into)");
  }
  CrossValidationResult out;
  out.folds = params.folds;
  std::map<std::string, double> correct;
  double model_ms = 0, ms = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto minutes_used = [&t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 60.0;
  };
  for (int f = 0; f < k; ++f) {
    const fs::path result_file = FoldResultPath(work, f);
    const fs::path ckpt = FoldCheckpointPath(work, f);
    nlohmann::json result;
    if (finished[f]) {
      result = std::move(*finished[f]);
      if (params.rescore) {
        // The fold's final checkpoint is the model its JSON scored.
        if (!fs::is_regular_file(ckpt, ec)) {
          throw DataError("--rescore: " + ckpt.string() + " is missing (fold " + std::to_string(f) + "'s checkpoint)");
        }
        if (observer) observer->OnFoldRescoring(f, k, ckpt);
        Rescore(params, SubsetImages(images, folds[f].test), f, result_file, ckpt, result);
      }
    } else {
      if (params.rescore) continue;  // scores what is finished; trains nothing
      // Data-parallel ranks must stop at the same fold: the fold starts on every rank, and the
      // ranks' agreed stop (rank 0's clock) ends it at once when the time is spent.
      const bool spent = params.train.max_minutes > 0 && minutes_used() >= params.train.max_minutes;
      if (spent && !dist.distributed()) break;
      const std::vector<LabeledImage> test = SubsetImages(images, folds[f].test);
      std::vector<LabeledImage> train = SubsetImages(images, folds[f].train);
      train.insert(train.end(), params.train_extra.begin(), params.train_extra.end());
      if (observer) observer->OnFoldTraining(f, k, train.size(), test.size());
      TrainConfig fold_train = params.train;  // max_minutes bounds the whole call
      if (params.train.max_minutes > 0) fold_train.max_minutes = std::max(1e-6, params.train.max_minutes - minutes_used());
      DistributedEnv fold_dist = dist;  // each fold's rendezvous keys apart (torchrun's store outlives a fold)
      fold_dist.run_tag = dist.run_tag + "-fold" + std::to_string(f);
      const TrainResult tr = TrainDetector(params.model, fold_train, train, {}, {ckpt, true},
                                           observer ? observer->FoldTrainObserver(f) : nullptr, fold_dist);
      if (!tr.finished) break;  // time limit: call again to continue
      auto detector = CreateInferenceDetector(ckpt, params.inference());
      const EvaluationResult r = Evaluate(*detector, test, {}, params.choose);
      result = FoldResultJson(f, r, tr.wall_s, params.scored_variant());
      if (writer) WriteFoldResult(result_file, result);
    }
    if (params.collect_per_image && !result.contains("per_image")) throw NoPerImageScores(result_file);
    Pool(out, correct, model_ms, ms, std::move(result), params.collect_per_image, f, result_file);
  }
  Finish(out, correct, model_ms, ms);
  if (params.rescore && out.folds_completed == 0) {
    throw DataError("--rescore: " + work.string() + " has no finished fold (foldK.json) to score again");
  }
  return out;
}

nlohmann::json EvaluationSummaryJson(const EvaluationResult& r, const std::filesystem::path& model) {
  return {{"images", r.overall.images()},
          {"split", "none"},
          {"folds", 0},
          {"accuracy", r.overall.AccuracyTable()},
          {"model_ms_per_image", r.model_ms_per_image},
          {"ms_per_image", r.ms_per_image},
          {"model", model.string()},
          {"per_folder", PerFolderJson(r)},
          {"skipped_no_ground_truth", r.overall.no_ground_truth()},
          {"angle_error_deg",
           {{"mean", r.angle_error.mean_deg}, {"p95", r.angle_error.p95_deg}, {"images", r.angle_error.images}}},
          {"top_k", TopKJson(r)},
          {"misses", MissCountsJson(r)}};
}

nlohmann::json CrossValidationSummaryJson(const CrossValidationResult& r, const std::string& split,
                                          const std::filesystem::path& work) {
  nlohmann::json out = {{"images", r.images},
          {"split", split},
          {"folds", r.folds},
          {"folds_completed", r.folds_completed},
          {"accuracy", r.accuracy},
          {"model_ms_per_image", r.model_ms_per_image},
          {"ms_per_image", r.ms_per_image},
          {"train_wall_s", r.train_wall_s},
          {"work", work.string()},
          {"per_fold", r.per_fold}};
  if (!r.top_k.empty()) out["top_k"] = r.top_k;
  return out;
}

std::string FormatEvaluationSummary(const nlohmann::json& out, const std::string& variant) {
  std::string s;
  Appendf(&s, "images %d, split %s, folds %d\n", out.at("images").get<int>(), out.at("split").get<std::string>().c_str(),
          out.at("folds").get<int>());
  Appendf(&s, "%-10s %s\n", "Jaccard >", "top-1 accuracy (|dtheta| < 30 deg)");
  for (const auto& [j, a] : out.at("accuracy").items()) Appendf(&s, "%-10s %.4f\n", j.c_str(), a.get<double>());
  if (out.contains("top_k")) {
    Appendf(&s, "%-10s", "top-k");
    for (double t : kReportedJaccardThresholds) Appendf(&s, " %7s", ("J>" + JaccardThresholdLabel(t)).c_str());
    s += "   (near-duplicates counted once)\n";
    for (const auto& [k, table] : out.at("top_k").items()) {
      Appendf(&s, "%-10s", ("top-" + k).c_str());
      for (double t : kReportedJaccardThresholds) Appendf(&s, " %7.4f", table.at(JaccardThresholdLabel(t)).get<double>());
      s += "\n";
    }
  }
  if (out.contains("misses")) {
    s += "at J > 0.25:";
    for (MissClass c : kMissClasses) {
      const int n = out.at("misses").value(ToString(c), 0);
      if (n > 0) Appendf(&s, " %s %d", ToString(c).c_str(), n);
    }
    s += "\n";
  }
  if (out.contains("mask_iou")) {
    Appendf(&s, "segmentation: mask IoU %.3f mean over %d images with object masks\n",
            out.at("mask_iou").at("mean").get<double>(), out.at("mask_iou").at("images").get<int>());
  }
  if (out.contains("object_boxes")) {
    const nlohmann::json& b = out.at("object_boxes");
    Appendf(&s,
            "object boxes: %d of %d found at rotated IoU > 0.5 (recall %.3f), %d of %d right (precision %.3f), best "
            "IoU %.3f mean, found ones' angle %.1f deg median\n",
            b.at("found").get<int>(), b.at("objects").get<int>(), b.at("recall").get<double>(), b.at("right").get<int>(),
            b.at("predicted").get<int>(), b.at("precision").get<double>(), b.at("mean_best_iou").get<double>(),
            b.at("median_angle_error_deg").get<double>());
  }
  if (out.contains("angle_error_deg")) {
    const nlohmann::json& a = out.at("angle_error_deg");
    Appendf(&s, "variant %s: angle error of the scored grasp %.2f deg mean, %.2f deg p95 (%d images)\n",
            variant.c_str(), a.at("mean").get<double>(), a.at("p95").get<double>(), a.at("images").get<int>());
  }
  Appendf(&s, "model %.1f ms/image, end to end %.1f ms/image\n", out.at("model_ms_per_image").get<double>(),
          out.at("ms_per_image").get<double>());
  return s;
}

}  // namespace graspkit::nets
