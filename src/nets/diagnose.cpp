// The detector's diagnosis on its own images (graspkit/nets/diagnose.h): one forward pass per
// image with Detect's intermediate stages, measured against the canvas ground truth.
#include "graspkit/nets/diagnose.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <sstream>

#include "graspkit/core/error.h"
#include "graspkit/core/grasp.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/core/stats.h"
#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/letterbox.h"
#include "nets/box_ops.h"
#include "nets/checkpoint.h"
#include "nets/grasp_rcnn.h"
#include "nets/image_tensor.h"
#include "nets/pyramid.h"
#include "nets/rpn.h"

namespace graspkit::nets {

namespace {

torch::Tensor ToTensor(const std::vector<CanvasBox>& boxes) {
  std::vector<float> v;
  for (const CanvasBox& b : boxes) {
    v.insert(v.end(), {static_cast<float>(b.x1), static_cast<float>(b.y1), static_cast<float>(b.x2),
                       static_cast<float>(b.y2)});
  }
  return torch::tensor(v, torch::kFloat32).view({-1, 4});
}

std::vector<double> ToVector(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kCPU, torch::kFloat64).contiguous().flatten();
  return {c.data_ptr<double>(), c.data_ptr<double>() + c.numel()};
}

// Truth i's best IoU with any row of `candidates` (both K×4 tensors on the CPU).
torch::Tensor BestIouTensor(const torch::Tensor& truth, const torch::Tensor& candidates) {
  if (candidates.size(0) == 0) return torch::zeros({truth.size(0)}, torch::kFloat32);
  return std::get<0>(BoxIou(truth, candidates).max(1));
}

torch::Tensor Widths(const torch::Tensor& b) { return b.select(1, 2) - b.select(1, 0); }
torch::Tensor Heights(const torch::Tensor& b) { return b.select(1, 3) - b.select(1, 1); }

void Append(std::vector<double>& to, const torch::Tensor& t) {
  const std::vector<double> v = ToVector(t);
  to.insert(to.end(), v.begin(), v.end());
}

// Every anchor of the canvas: the pyramid's maps are ceil(side / stride) cells (each stride-2
// convolution and pooling of the backbone rounds up).
torch::Tensor CanvasAnchors(const std::vector<double>& sizes, const ModelConfig& c) {
  const std::vector<int>& strides = FeaturePyramidImpl::Strides();
  std::vector<torch::Tensor> maps;
  for (int s : strides)
    maps.push_back(torch::empty({1, 1, (c.input_height + s - 1) / s, (c.input_width + s - 1) / s}));
  return torch::cat(AnchorGenerator(sizes, c.anchor_ratios, strides).Generate(maps));
}

std::vector<double> Openings(const torch::Tensor& truth) { return ToVector(Widths(truth)); }

// The samples of one folder, gathered image by image, summarised at the end.
struct Samples {
  std::vector<double> opening, jaw;
  std::vector<double> best_w, best_h, prop_w, prop_h, dec_w, dec_h, prop_iou, dec_iou;
  std::array<std::vector<double>, 4> target, predicted;
  std::vector<double> top1_w, top1_h, truth_w, truth_h, top1_wr, top1_hr, first_rank;
  double rpn_candidates = 0, proposals = 0, candidates = 0;
};

// The image's ranking, added to `r` (scores and bins as the candidates; kept the detections' rows).
void AddRanking(const std::vector<Grasp>& truth, const std::vector<Grasp>& candidates,
                const torch::Tensor& boxes, const std::vector<double>& bins, const std::vector<int64_t>& kept,
                double nms_iou, RankingCounts& r, std::vector<double>& first_rank) {
  ++r.images;
  std::vector<char> correct(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) correct[i] = IsCorrectGrasp(candidates[i], truth) ? 1 : 0;
  std::vector<int64_t> by_score(candidates.size());
  std::iota(by_score.begin(), by_score.end(), 0);
  std::stable_sort(by_score.begin(), by_score.end(),
                   [&](int64_t a, int64_t b) { return candidates[a].score > candidates[b].score; });
  const auto any_in_first = [&](const std::vector<int64_t>& order, int k) {
    for (int i = 0; i < k && i < static_cast<int>(order.size()); ++i) {
      if (correct[order[i]]) return true;
    }
    return false;
  };
  for (size_t k = 0; k < kDiagnoseBestOfK.size(); ++k) {
    r.best_of_detections[k] += any_in_first(kept, kDiagnoseBestOfK[k]) ? 1 : 0;
    r.best_of_candidates[k] += any_in_first(by_score, kDiagnoseBestOfK[k]) ? 1 : 0;
  }
  const auto best_correct =
      std::find_if(by_score.begin(), by_score.end(), [&](int64_t i) { return correct[i] != 0; });
  if (best_correct != by_score.end()) r.any_candidate_correct += 1;
  for (size_t i = 0; i < kept.size(); ++i) {
    if (correct[kept[i]]) {
      first_rank.push_back(static_cast<double>(i + 1));
      break;
    }
  }
  if (!kept.empty() && correct[kept[0]]) {
    ++r.top1_correct;
    return;
  }
  if (best_correct == by_score.end()) {
    ++r.wrong_without_correct;
    return;
  }
  const int64_t c = *best_correct;
  if (std::find(kept.begin(), kept.end(), c) != kept.end()) {
    ++r.wrong_kept_below;
    return;
  }
  // Greedy NMS by decreasing score: the first kept box of its bin that overlaps it too much.
  const torch::Tensor iou = BoxIou(boxes.narrow(0, c, 1), boxes).squeeze(0);
  const float* o = iou.data_ptr<float>();
  for (size_t i = 0; i < kept.size(); ++i) {
    const int64_t k = kept[i];
    if (bins[k] == bins[c] && candidates[k].score >= candidates[c].score && o[k] > nms_iou) {
      ++(i == 0 ? r.wrong_suppressed_by_top1 : r.wrong_suppressed_by_other);
      return;
    }
  }
  ++r.wrong_cut;
}

FolderDiagnosis DiagnoseFolder(GraspRcnn& model, torch::Device device, const std::string& folder,
                               const std::vector<torch::Tensor>& anchor_sets, const DiagnoseOptions& options,
                               const DiagnoseProgress& progress) {
  const ModelConfig& c = model->config();
  const cv::Size canvas(c.input_width, c.input_height);
  const cv::Scalar fill = FillColour(c);
  const PixelNormalization norm = PixelNormalizationOf(c);
  AugmentConfig plain;
  plain.enabled = false;
  std::mt19937_64 rng(0);  // unused without augmentation

  std::vector<LabeledImage> images = LoadCornellImages({folder}, {}, ImagePixels::kStreamed);
  if (options.max_images > 0 && static_cast<int>(images.size()) > options.max_images)
    images.resize(options.max_images);
  FolderDiagnosis d;
  d.folder = folder;
  d.alternative_anchors.resize(anchor_sets.size() - 1);
  Samples s;
  const double clamp = kHeadBoxWeights[2] * kDecodeMaxLogScale;
  d.regression.delta_clamp = clamp;
  for (size_t n = 0; n < images.size(); ++n) {
    const CanvasSample sample =
        AugmentToCanvas(PixelsOf(images[n]), images[n].grasps, canvas, plain, fill, rng);
    if (progress) progress(folder, static_cast<int>(n + 1), static_cast<int>(images.size()));
    if (sample.grasps.empty()) continue;
    const std::vector<Grasp>& truth = sample.grasps;
    const torch::Tensor t = GraspsToTargets(truth, c.angle_bins, torch::kCPU).boxes;
    const torch::Tensor x = BgrImageToTensor(sample.bgr, norm).unsqueeze(0).to(device);
    std::vector<DetectionStages> stages;
    {
      torch::NoGradGuard no_grad;
      model->Detect(x, &stages);
    }
    const auto cpu = [](const torch::Tensor& v) { return v.to(torch::kCPU).contiguous(); };
    const DetectionStages st{cpu(stages[0].rpn_candidates),  cpu(stages[0].proposals),
                             cpu(stages[0].head_deltas),     cpu(stages[0].head_boxes),
                             cpu(stages[0].candidate_boxes), cpu(stages[0].candidate_scores),
                             cpu(stages[0].candidate_bins),  cpu(stages[0].kept)};
    ++d.images;
    d.truths += static_cast<int>(t.size(0));
    const std::vector<double> openings = Openings(t);
    Append(s.opening, Widths(t));
    Append(s.jaw, Heights(t));
    d.anchors.Add(ToVector(BestIouTensor(t, anchor_sets[0])), openings);
    for (size_t a = 1; a < anchor_sets.size(); ++a) {
      d.alternative_anchors[a - 1].Add(ToVector(BestIouTensor(t, anchor_sets[a])), openings);
    }
    d.rpn_candidates.Add(ToVector(BestIouTensor(t, st.rpn_candidates)), openings);
    d.proposals.Add(ToVector(BestIouTensor(t, st.proposals)), openings);
    s.rpn_candidates += static_cast<double>(st.rpn_candidates.size(0));
    s.proposals += static_cast<double>(st.proposals.size(0));
    s.candidates += static_cast<double>(st.candidate_boxes.size(0));

    // Regression: each truth's best proposal, and the head's positives as training matches them.
    RegressionStats& reg = d.regression;
    if (st.proposals.size(0) > 0) {
      const torch::Tensor iou = BoxIou(t, st.proposals);  // G×K
      const torch::Tensor best = std::get<1>(iou.max(1));
      const torch::Tensor bp = st.proposals.index_select(0, best);
      Append(s.best_w, Widths(bp) / Widths(t));
      Append(s.best_h, Heights(bp) / Heights(t));
      auto [best_iou, gt] = iou.max(0);
      const torch::Tensor pos = torch::nonzero(best_iou >= c.head_fg_iou).flatten();
      reg.positives += static_cast<int>(pos.numel());
      if (pos.numel() > 0) {
        const torch::Tensor prop = st.proposals.index_select(0, pos);
        const torch::Tensor tb = t.index_select(0, gt.index_select(0, pos));
        const torch::Tensor dec = st.head_boxes.index_select(0, pos);
        Append(s.prop_w, Widths(prop) / Widths(tb));
        Append(s.prop_h, Heights(prop) / Heights(tb));
        Append(s.dec_w, Widths(dec) / Widths(tb));
        Append(s.dec_h, Heights(dec) / Heights(tb));
        Append(s.prop_iou, PairedBoxIou(prop, tb));
        Append(s.dec_iou, PairedBoxIou(dec, tb));
        const torch::Tensor target = EncodeBoxes(prop, tb, kHeadBoxWeights);
        const torch::Tensor predicted = st.head_deltas.index_select(0, pos);
        for (int k = 0; k < 4; ++k) {
          Append(s.target[k], target.select(1, k));
          Append(s.predicted[k], predicted.select(1, k));
        }
        reg.targets_beyond_clamp +=
            static_cast<int>((target.narrow(1, 2, 2).abs() > clamp).any(1).sum().item<int64_t>());
      }
    }

    // Ranking: the candidates as grasps (bin centre angles), the detections their kept rows.
    RawDetections cand;
    cand.boxes = st.candidate_boxes;
    cand.scores = st.candidate_scores;
    cand.bins = st.candidate_bins;
    const std::vector<Grasp> candidates = DetectionsToGrasps(cand, c.angle_bins);
    const std::vector<double> bins = ToVector(st.candidate_bins);
    const torch::Tensor kept_t = st.kept.to(torch::kInt64);
    const std::vector<int64_t> kept(kept_t.data_ptr<int64_t>(), kept_t.data_ptr<int64_t>() + kept_t.numel());
    AddRanking(truth, candidates, st.candidate_boxes, bins, kept, c.head_nms_iou, d.ranking, s.first_rank);

    // The top-1 against the truth whose box it overlaps most.
    if (!kept.empty()) {
      const torch::Tensor top = st.candidate_boxes.narrow(0, kept[0], 1);
      auto [iou, g] = BoxIou(top, t).max(1);
      if (iou.item<float>() > 0) {
        ++reg.top1_matched;
        const torch::Tensor tb = t.index_select(0, g);
        Append(s.top1_w, Widths(top));
        Append(s.top1_h, Heights(top));
        Append(s.truth_w, Widths(tb));
        Append(s.truth_h, Heights(tb));
        Append(s.top1_wr, Widths(top) / Widths(tb));
        Append(s.top1_hr, Heights(top) / Heights(tb));
      }
    }
  }
  if (d.images > 0) {
    d.rpn_candidates_per_image = s.rpn_candidates / d.images;
    d.proposals_per_image = s.proposals / d.images;
    d.candidates_per_image = s.candidates / d.images;
  }
  d.truth_opening_px = SpreadOf(s.opening);
  d.truth_jaw_px = SpreadOf(s.jaw);
  d.ranking.first_correct_rank = SpreadOf(s.first_rank);
  RegressionStats& r = d.regression;
  r.best_proposal_w_ratio = SpreadOf(s.best_w);
  r.best_proposal_h_ratio = SpreadOf(s.best_h);
  r.proposal_w_ratio = SpreadOf(s.prop_w);
  r.proposal_h_ratio = SpreadOf(s.prop_h);
  r.decoded_w_ratio = SpreadOf(s.dec_w);
  r.decoded_h_ratio = SpreadOf(s.dec_h);
  r.proposal_iou = SpreadOf(s.prop_iou);
  r.decoded_iou = SpreadOf(s.dec_iou);
  for (int k = 0; k < 4; ++k) {
    r.target_deltas[k] = SpreadOf(s.target[k]);
    r.predicted_deltas[k] = SpreadOf(s.predicted[k]);
  }
  r.top1_w_px = SpreadOf(s.top1_w);
  r.top1_h_px = SpreadOf(s.top1_h);
  r.truth_w_px = SpreadOf(s.truth_w);
  r.truth_h_px = SpreadOf(s.truth_h);
  r.top1_w_ratio = SpreadOf(s.top1_wr);
  r.top1_h_ratio = SpreadOf(s.top1_hr);
  return d;
}

// ---------------------------------------------------------------- report

std::string Join(const std::vector<double>& v) {
  std::ostringstream os;
  for (size_t i = 0; i < v.size(); ++i) os << (i ? "," : "") << v[i];
  return os.str();
}

std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

std::string Pct(int n, int of) { return of > 0 ? Fmt("%.1f %%", 100.0 * n / of) : "–"; }

nlohmann::json SpreadJson(const Spread& s) {
  return {{"count", s.count},   {"min", s.min}, {"p05", s.p05}, {"p25", s.p25},
          {"median", s.median}, {"p75", s.p75}, {"p95", s.p95}, {"max", s.max}};
}

nlohmann::json RecallJson(const RecallTable& t) {
  const auto counts = [](const RecallCounts& c) {
    return nlohmann::json{{"truths", c.truths},
                          {"at_0.5", c.at_05},
                          {"at_0.7", c.at_07},
                          {"recall_0.5", c.Recall05()},
                          {"recall_0.7", c.Recall07()}};
  };
  nlohmann::json j{{"all", counts(t.all)}};
  for (int b = 0; b < kOpeningBuckets; ++b) j["opening_px"][OpeningBucketLabel(b)] = counts(t.by_opening[b]);
  return j;
}

std::string RecallCell(const RecallCounts& c) {
  if (c.truths == 0) return "– (0)";
  return Fmt("%.1f / %.1f %%", 100.0 * c.Recall05(), 100.0 * c.Recall07()) + " (" + std::to_string(c.truths) +
         ")";
}

std::string SpreadCell(const Spread& s, const char* f = "%.2f") {
  if (s.count == 0) return "–";
  return Fmt(f, s.median) + " [" + Fmt(f, s.p05) + ", " + Fmt(f, s.p95) + "]";
}

// A Markdown table: one row per line of `rows`, one column per folder.
std::string Table(
    const std::string& head, const Diagnosis& d,
    const std::vector<std::pair<std::string, std::function<std::string(const FolderDiagnosis&)>>>& rows) {
  std::ostringstream os;
  os << "| " << head << " |";
  for (const FolderDiagnosis& f : d.folders)
    os << " " << std::filesystem::path(f.folder).filename().string() << " |";
  os << "\n|---|";
  for (size_t i = 0; i < d.folders.size(); ++i) os << "---|";
  os << "\n";
  for (const auto& [name, cell] : rows) {
    os << "| " << name << " |";
    for (const FolderDiagnosis& f : d.folders) os << " " << cell(f) << " |";
    os << "\n";
  }
  return os.str() + "\n";
}

}  // namespace

std::vector<double> BestIous(const std::vector<CanvasBox>& truth, const std::vector<CanvasBox>& candidates) {
  if (truth.empty()) return {};
  return ToVector(BestIouTensor(ToTensor(truth), ToTensor(candidates)));
}

int OpeningBucket(double opening_px) {
  int b = 0;
  while (b < static_cast<int>(kOpeningEdgesPx.size()) && opening_px >= kOpeningEdgesPx[b]) ++b;
  return b;
}

std::string OpeningBucketLabel(int bucket) {
  GRASPKIT_CHECK_ARG(bucket >= 0 && bucket < kOpeningBuckets, "opening bucket: expected 0..",
                     kOpeningBuckets - 1, ", got ", bucket);
  const auto edge = [](double e) { return std::to_string(static_cast<int>(e)); };
  if (bucket == 0) return "<" + edge(kOpeningEdgesPx.front());
  if (bucket == kOpeningBuckets - 1) return ">=" + edge(kOpeningEdgesPx.back());
  return edge(kOpeningEdgesPx[bucket - 1]) + "-" + edge(kOpeningEdgesPx[bucket]);
}

void RecallTable::Add(const std::vector<double>& best_iou, const std::vector<double>& opening_px) {
  GRASPKIT_CHECK_ARG(best_iou.size() == opening_px.size(), "RecallTable::Add: expected one opening per IoU (",
                     best_iou.size(), "), got ", opening_px.size());
  for (size_t i = 0; i < best_iou.size(); ++i) {
    for (RecallCounts* c : {&all, &by_opening[OpeningBucket(opening_px[i])]}) {
      ++c->truths;
      c->at_05 += best_iou[i] >= 0.5 ? 1 : 0;
      c->at_07 += best_iou[i] >= 0.7 ? 1 : 0;
    }
  }
}

Spread SpreadOf(const std::vector<double>& values) {
  Spread s;
  if (values.empty()) return s;
  s.count = static_cast<int>(values.size());
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  s.p05 = Percentile(values, 0.05);
  s.p25 = Percentile(values, 0.25);
  s.median = Percentile(values, 0.5);
  s.p75 = Percentile(values, 0.75);
  s.p95 = Percentile(values, 0.95);
  return s;
}

Diagnosis DiagnoseDetector(const std::filesystem::path& checkpoint, const std::vector<std::string>& folders,
                           const DiagnoseOptions& options, const DiagnoseProgress& progress) {
  GRASPKIT_CHECK_ARG(options.threads >= 1, "threads: expected ≥ 1, got ", options.threads);
  GRASPKIT_CHECK_ARG(options.max_images >= 0, "max_images: expected ≥ 0, got ", options.max_images);
  GRASPKIT_CHECK_ARG(options.proposals >= 0, "proposals: expected ≥ 0, got ", options.proposals);
  GRASPKIT_CHECK_ARG(!folders.empty(), "diagnose: expected at least one data folder");
  for (const std::vector<double>& sizes : options.anchor_sizes) {
    GRASPKIT_CHECK_ARG(sizes.size() == 4, "anchor sizes: expected 4 (P2..P5), got ", sizes.size());
    for (double v : sizes)
      GRASPKIT_CHECK_ARG(std::isfinite(v) && v > 0, "anchor sizes: expected > 0, got ", v);
  }
  const torch::Device device = ParseDevice(options.device);
  at::set_num_threads(options.threads);
  InferenceEdit edit;
  if (options.proposals > 0) edit = [&](ModelConfig& c) { c.rpn_post_nms_test = options.proposals; };
  GraspRcnn model = LoadCheckpoint(checkpoint, torch::kCPU, edit).model;
  model->to(device);
  model->eval();
  Diagnosis d;
  d.model = checkpoint;
  d.config = model->config();
  d.anchor_sizes = options.anchor_sizes;
  std::vector<torch::Tensor> anchor_sets{CanvasAnchors(d.config.anchor_sizes, d.config)};
  for (const std::vector<double>& sizes : options.anchor_sizes)
    anchor_sets.push_back(CanvasAnchors(sizes, d.config));
  for (const std::string& folder : folders)
    d.folders.push_back(DiagnoseFolder(model, device, folder, anchor_sets, options, progress));
  return d;
}

nlohmann::json DiagnosisJson(const Diagnosis& d) {
  nlohmann::json out{{"model", d.model.string()},
                     {"anchor_sizes", d.config.anchor_sizes},
                     {"canvas", {d.config.input_width, d.config.input_height}},
                     {"rpn_post_nms_test", d.config.rpn_post_nms_test},
                     {"head_nms_iou", d.config.head_nms_iou},
                     {"folders", nlohmann::json::array()}};
  for (const FolderDiagnosis& f : d.folders) {
    nlohmann::json j{{"folder", f.folder},
                     {"images", f.images},
                     {"truths", f.truths},
                     {"truth_opening_px", SpreadJson(f.truth_opening_px)},
                     {"truth_jaw_px", SpreadJson(f.truth_jaw_px)},
                     {"rpn_candidates_per_image", f.rpn_candidates_per_image},
                     {"proposals_per_image", f.proposals_per_image},
                     {"candidates_per_image", f.candidates_per_image}};
    j["recall"] = {{"anchors", RecallJson(f.anchors)},
                   {"rpn_pre_nms", RecallJson(f.rpn_candidates)},
                   {"proposals", RecallJson(f.proposals)},
                   {"alternative_anchors", nlohmann::json::array()}};
    for (size_t a = 0; a < f.alternative_anchors.size(); ++a) {
      j["recall"]["alternative_anchors"].push_back(
          {{"anchor_sizes", d.anchor_sizes[a]}, {"recall", RecallJson(f.alternative_anchors[a])}});
    }
    const RankingCounts& r = f.ranking;
    j["ranking"] = {{"images", r.images},
                    {"any_candidate_correct", r.any_candidate_correct},
                    {"top1_correct", r.top1_correct},
                    {"wrong_without_correct", r.wrong_without_correct},
                    {"wrong_kept_below", r.wrong_kept_below},
                    {"wrong_suppressed_by_top1", r.wrong_suppressed_by_top1},
                    {"wrong_suppressed_by_other", r.wrong_suppressed_by_other},
                    {"wrong_cut", r.wrong_cut},
                    {"first_correct_rank", SpreadJson(r.first_correct_rank)}};
    for (size_t k = 0; k < kDiagnoseBestOfK.size(); ++k) {
      const std::string key = std::to_string(kDiagnoseBestOfK[k]);
      j["ranking"]["best_of_detections"][key] = r.best_of_detections[k];
      j["ranking"]["best_of_candidates"][key] = r.best_of_candidates[k];
    }
    const RegressionStats& g = f.regression;
    const char* names[4] = {"dx", "dy", "dw", "dh"};
    nlohmann::json deltas;
    for (int k = 0; k < 4; ++k) {
      deltas["target"][names[k]] = SpreadJson(g.target_deltas[k]);
      deltas["predicted"][names[k]] = SpreadJson(g.predicted_deltas[k]);
    }
    j["regression"] = {{"best_proposal_w_ratio", SpreadJson(g.best_proposal_w_ratio)},
                       {"best_proposal_h_ratio", SpreadJson(g.best_proposal_h_ratio)},
                       {"positives", g.positives},
                       {"proposal_w_ratio", SpreadJson(g.proposal_w_ratio)},
                       {"proposal_h_ratio", SpreadJson(g.proposal_h_ratio)},
                       {"decoded_w_ratio", SpreadJson(g.decoded_w_ratio)},
                       {"decoded_h_ratio", SpreadJson(g.decoded_h_ratio)},
                       {"proposal_iou", SpreadJson(g.proposal_iou)},
                       {"decoded_iou", SpreadJson(g.decoded_iou)},
                       {"deltas", deltas},
                       {"delta_clamp", g.delta_clamp},
                       {"targets_beyond_clamp", g.targets_beyond_clamp},
                       {"top1_matched", g.top1_matched},
                       {"top1_w_px", SpreadJson(g.top1_w_px)},
                       {"top1_h_px", SpreadJson(g.top1_h_px)},
                       {"truth_w_px", SpreadJson(g.truth_w_px)},
                       {"truth_h_px", SpreadJson(g.truth_h_px)},
                       {"top1_w_ratio", SpreadJson(g.top1_w_ratio)},
                       {"top1_h_ratio", SpreadJson(g.top1_h_ratio)}};
    out["folders"].push_back(j);
  }
  return out;
}

std::string FormatDiagnosis(const Diagnosis& d) {
  using Row = std::pair<std::string, std::function<std::string(const FolderDiagnosis&)>>;
  const ModelConfig& c = d.config;
  std::ostringstream os;
  os << "model " << d.model.string() << ": canvas " << c.input_width << "x" << c.input_height << ", anchors "
     << Join(c.anchor_sizes) << ", " << c.rpn_post_nms_test
     << " proposals after the RPN's NMS, grasp NMS at IoU " << c.head_nms_iou << "\n\n";

  std::vector<Row> rows{
      {"images / ground truths",
       [](const FolderDiagnosis& f) { return std::to_string(f.images) + " / " + std::to_string(f.truths); }},
      {"opening w px, median [p05, p95]",
       [](const FolderDiagnosis& f) { return SpreadCell(f.truth_opening_px, "%.1f"); }},
      {"jaw h px", [](const FolderDiagnosis& f) { return SpreadCell(f.truth_jaw_px, "%.1f"); }},
      {"per image: RPN boxes before NMS / proposals / candidates", [](const FolderDiagnosis& f) {
         return Fmt("%.0f / %.0f / %.0f", f.rpn_candidates_per_image, f.proposals_per_image,
                    f.candidates_per_image);
       }}};
  os << Table("ground truth (canvas)", d, rows);

  rows.clear();
  const auto recall_rows = [&](const std::string& name,
                               const std::function<const RecallTable&(const FolderDiagnosis&)>& of) {
    rows.push_back({name + ", all", [of](const FolderDiagnosis& f) { return RecallCell(of(f).all); }});
    for (int b = 0; b < kOpeningBuckets; ++b) {
      rows.push_back({name + ", w " + OpeningBucketLabel(b),
                      [of, b](const FolderDiagnosis& f) { return RecallCell(of(f).by_opening[b]); }});
    }
  };
  recall_rows("anchors " + Join(c.anchor_sizes),
              [](const FolderDiagnosis& f) -> const RecallTable& { return f.anchors; });
  for (size_t a = 0; a < d.anchor_sizes.size(); ++a) {
    recall_rows("anchors " + Join(d.anchor_sizes[a]),
                [a](const FolderDiagnosis& f) -> const RecallTable& { return f.alternative_anchors[a]; });
  }
  recall_rows("RPN before NMS",
              [](const FolderDiagnosis& f) -> const RecallTable& { return f.rpn_candidates; });
  recall_rows("proposals (" + std::to_string(c.rpn_post_nms_test) + ")",
              [](const FolderDiagnosis& f) -> const RecallTable& { return f.proposals; });
  os << Table("recall of ground-truth boxes at IoU >= 0.5 / 0.7 (truths)", d, rows);

  rows.clear();
  rows.push_back({"a candidate is correct (before the grasp NMS)", [](const FolderDiagnosis& f) {
                    return Pct(f.ranking.any_candidate_correct, f.ranking.images);
                  }});
  for (size_t k = 0; k < kDiagnoseBestOfK.size(); ++k) {
    rows.push_back(
        {"correct in the top " + std::to_string(kDiagnoseBestOfK[k]) + " detections (after NMS)",
         [k](const FolderDiagnosis& f) { return Pct(f.ranking.best_of_detections[k], f.ranking.images); }});
  }
  for (size_t k = 1; k < kDiagnoseBestOfK.size(); ++k) {
    rows.push_back(
        {"correct in the top " + std::to_string(kDiagnoseBestOfK[k]) + " candidates (no NMS)",
         [k](const FolderDiagnosis& f) { return Pct(f.ranking.best_of_candidates[k], f.ranking.images); }});
  }
  const auto count = [](int RankingCounts::*m) {
    return [m](const FolderDiagnosis& f) { return std::to_string(f.ranking.*m); };
  };
  rows.push_back({"top-1 wrong: no correct candidate", count(&RankingCounts::wrong_without_correct)});
  rows.push_back({"top-1 wrong: best correct kept, ranked lower", count(&RankingCounts::wrong_kept_below)});
  rows.push_back(
      {"top-1 wrong: best correct suppressed by the top-1", count(&RankingCounts::wrong_suppressed_by_top1)});
  rows.push_back({"top-1 wrong: best correct suppressed by another wrong one",
                  count(&RankingCounts::wrong_suppressed_by_other)});
  rows.push_back({"top-1 wrong: best correct cut by the detection cap", count(&RankingCounts::wrong_cut)});
  rows.push_back({"rank of the first correct detection, median [p05, p95]",
                  [](const FolderDiagnosis& f) { return SpreadCell(f.ranking.first_correct_rank, "%.0f"); }});
  os << Table("ranking (J > 0.25, < 30 deg), images", d, rows);

  rows.clear();
  const auto spread = [](Spread RegressionStats::*m) {
    return [m](const FolderDiagnosis& f) { return SpreadCell(f.regression.*m); };
  };
  rows.push_back(
      {"each truth's best proposal: w / truth w", spread(&RegressionStats::best_proposal_w_ratio)});
  rows.push_back(
      {"each truth's best proposal: h / truth h", spread(&RegressionStats::best_proposal_h_ratio)});
  rows.push_back({"head positives (IoU >= fg) per image", [](const FolderDiagnosis& f) {
                    return f.images > 0 ? Fmt("%.1f", static_cast<double>(f.regression.positives) / f.images)
                                        : "–";
                  }});
  rows.push_back({"positives: proposal w / truth w", spread(&RegressionStats::proposal_w_ratio)});
  rows.push_back({"positives: after the head, w / truth w", spread(&RegressionStats::decoded_w_ratio)});
  rows.push_back({"positives: proposal h / truth h", spread(&RegressionStats::proposal_h_ratio)});
  rows.push_back({"positives: after the head, h / truth h", spread(&RegressionStats::decoded_h_ratio)});
  rows.push_back({"positives: box IoU, proposal", spread(&RegressionStats::proposal_iou)});
  rows.push_back({"positives: box IoU, after the head", spread(&RegressionStats::decoded_iou)});
  const char* names[4] = {"dx", "dy", "dw", "dh"};
  for (int k = 0; k < 4; ++k) {
    rows.push_back({std::string("delta ") + names[k] + ": target",
                    [k](const FolderDiagnosis& f) { return SpreadCell(f.regression.target_deltas[k]); }});
    rows.push_back({std::string("delta ") + names[k] + ": predicted",
                    [k](const FolderDiagnosis& f) { return SpreadCell(f.regression.predicted_deltas[k]); }});
  }
  rows.push_back(
      {"targets beyond the decode clamp (|dw|, |dh| > " +
           Fmt("%.1f", kHeadBoxWeights[2] * kDecodeMaxLogScale) + ")",
       [](const FolderDiagnosis& f) { return std::to_string(f.regression.targets_beyond_clamp); }});
  rows.push_back({"top-1 w px (its truth's w px)", [](const FolderDiagnosis& f) {
                    return SpreadCell(f.regression.top1_w_px, "%.1f") + " (" +
                           SpreadCell(f.regression.truth_w_px, "%.1f") + ")";
                  }});
  rows.push_back({"top-1 h px (its truth's h px)", [](const FolderDiagnosis& f) {
                    return SpreadCell(f.regression.top1_h_px, "%.1f") + " (" +
                           SpreadCell(f.regression.truth_h_px, "%.1f") + ")";
                  }});
  rows.push_back({"top-1 w / truth w", spread(&RegressionStats::top1_w_ratio)});
  rows.push_back({"top-1 h / truth h", spread(&RegressionStats::top1_h_ratio)});
  os << Table("regression (canvas px), median [p05, p95]", d, rows);
  return os.str();
}

}  // namespace graspkit::nets
