// The RPN (rpn.h), the grasp head (grasp_head.h) and the assembled detector (grasp_rcnn.h), in one
// translation unit (LibTorch headers are slow to compile, so the torch sources are few). The
// stage-2 heads (stage2_heads.h) are stage2_heads.cpp.
#include <algorithm>
#include <cmath>

#include <torch/torch.h>

#include "graspkit/core/error.h"
#include "nets/box_ops.h"
#include "nets/grasp_rcnn.h"
#include "nets/roi_align.h"

namespace graspkit::nets {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

namespace {

// Labels per anchor/proposal: matched ground-truth index, or -1 (background), -2 (ignored).
// With `low_quality`, each ground truth's best anchors are positive too (Ren et al. §3.1.2).
torch::Tensor Match(const torch::Tensor& iou /*G×K*/, double fg, double bg, bool low_quality) {
  const int64_t k = iou.size(1);
  if (iou.size(0) == 0) return torch::full({k}, -1, torch::TensorOptions().dtype(torch::kInt64).device(iou.device()));
  auto [best, idx] = iou.max(0);
  torch::Tensor matches = idx.clone();
  matches.masked_fill_(best < fg, -2);
  matches.masked_fill_(best < bg, -1);
  if (low_quality) {
    const torch::Tensor highest = std::get<0>(iou.max(1));  // G
    const torch::Tensor pairs = torch::nonzero((iou == highest.unsqueeze(1)) & (highest.unsqueeze(1) > 0));
    if (pairs.size(0) > 0) {
      const torch::Tensor anchors = pairs.select(1, 1);
      matches.index_put_({anchors}, idx.index_select(0, anchors));
    }
  }
  return matches;
}

// Random subset of positives (matches ≥ 0) and negatives (== -1): at most `batch` in all, at most
// batch·fraction positive. Returns (positive indices, negative indices).
std::pair<torch::Tensor, torch::Tensor> Sample(const torch::Tensor& matches, int64_t batch, double fraction) {
  const torch::Tensor pos = torch::nonzero(matches >= 0).flatten();
  const torch::Tensor neg = torch::nonzero(matches == -1).flatten();
  const int64_t num_pos = std::min<int64_t>(pos.numel(), static_cast<int64_t>(batch * fraction));
  const int64_t num_neg = std::min<int64_t>(neg.numel(), batch - num_pos);
  const auto opts = torch::TensorOptions().dtype(torch::kInt64).device(matches.device());
  const torch::Tensor p = pos.index_select(0, torch::randperm(pos.numel(), opts).narrow(0, 0, num_pos));
  const torch::Tensor n = neg.index_select(0, torch::randperm(neg.numel(), opts).narrow(0, 0, num_neg));
  return {p, n};
}

torch::Tensor SmoothL1Sum(const torch::Tensor& input, const torch::Tensor& target) {
  return F::smooth_l1_loss(input, target, F::SmoothL1LossFuncOptions().reduction(torch::kSum).beta(1.0 / 9.0));
}

}  // namespace

// ---------------------------------------------------------------- anchors

AnchorGenerator::AnchorGenerator(std::vector<double> sizes, std::vector<double> ratios, std::vector<int> strides)
    : sizes_(std::move(sizes)), ratios_(std::move(ratios)), strides_(std::move(strides)) {
  GRASPKIT_CHECK_ARG(sizes_.size() == strides_.size() && !sizes_.empty(), "AnchorGenerator: expected one size per level (",
                     strides_.size(), "), got ", sizes_.size());
  GRASPKIT_CHECK_ARG(!ratios_.empty(), "AnchorGenerator: expected at least one ratio");
  for (double s : sizes_) GRASPKIT_CHECK_ARG(s > 0, "AnchorGenerator: sizes must be > 0, got ", s);
  for (double r : ratios_) GRASPKIT_CHECK_ARG(r > 0, "AnchorGenerator: ratios must be > 0, got ", r);
}

std::vector<torch::Tensor> AnchorGenerator::Generate(const std::vector<torch::Tensor>& features) const {
  GRASPKIT_CHECK_ARG(features.size() == strides_.size(), "AnchorGenerator: expected ", strides_.size(),
                     " feature maps, got ", features.size());
  std::vector<torch::Tensor> out;
  for (size_t l = 0; l < features.size(); ++l) {
    const auto opts = torch::TensorOptions().dtype(torch::kFloat32).device(features[l].device());
    std::vector<float> base;
    for (double r : ratios_) {
      const double w = sizes_[l] / std::sqrt(r), h = sizes_[l] * std::sqrt(r);
      base.insert(base.end(), {static_cast<float>(-w / 2), static_cast<float>(-h / 2), static_cast<float>(w / 2),
                               static_cast<float>(h / 2)});
    }
    const torch::Tensor cell = torch::tensor(base).view({-1, 4}).to(features[l].device());
    const int64_t h = features[l].size(2), w = features[l].size(3);
    const double s = strides_[l];
    const torch::Tensor xs = (torch::arange(w, opts) + 0.5) * s;
    const torch::Tensor ys = (torch::arange(h, opts) + 0.5) * s;
    const std::vector<torch::Tensor> mesh = torch::meshgrid({ys, xs}, "ij");
    const torch::Tensor cx = mesh[1].reshape({-1}), cy = mesh[0].reshape({-1});
    const torch::Tensor shifts = torch::stack({cx, cy, cx, cy}, 1);  // HW×4
    out.push_back((shifts.unsqueeze(1) + cell.unsqueeze(0)).reshape({-1, 4}));
  }
  return out;
}

// ---------------------------------------------------------------- RPN

RpnHeadImpl::RpnHeadImpl(int64_t channels, int64_t anchors_per_location) : anchors_(anchors_per_location) {
  conv_ = register_module("conv", FastConv2d(channels, channels, 3, 1, 1));
  cls_ = register_module("cls", FastConv2d(channels, anchors_per_location, 1));
  reg_ = register_module("reg", FastConv2d(channels, anchors_per_location * 4, 1));
  torch::NoGradGuard no_grad;
  for (auto* conv : {&conv_, &cls_, &reg_}) {
    nn::init::normal_((*conv)->weight, 0.0, 0.01);
    nn::init::zeros_((*conv)->bias);
  }
}

std::pair<std::vector<torch::Tensor>, std::vector<torch::Tensor>> RpnHeadImpl::forward(
    const std::vector<torch::Tensor>& features) {
  std::vector<torch::Tensor> logits, deltas;
  for (const torch::Tensor& f : features) {
    const torch::Tensor t = torch::relu(conv_(f));
    const int64_t n = f.size(0), h = f.size(2), w = f.size(3);
    logits.push_back(cls_(t).permute({0, 2, 3, 1}).reshape({n, -1}));
    deltas.push_back(reg_(t).view({n, anchors_, 4, h, w}).permute({0, 3, 4, 1, 2}).reshape({n, -1, 4}));
  }
  return {logits, deltas};
}

RegionProposalNetworkImpl::RegionProposalNetworkImpl(const ModelConfig& config, int64_t channels)
    : config_(config), anchors_(config.anchor_sizes, config.anchor_ratios, FeaturePyramidImpl::Strides()) {
  head_ = register_module("head", RpnHead(channels, anchors_.anchors_per_location()));
}

RpnOutput RegionProposalNetworkImpl::forward(const std::vector<torch::Tensor>& features, int64_t image_height,
                                             int64_t image_width, const std::vector<GraspTargets>* targets) {
  const auto [logits, deltas] = head_(features);
  const std::vector<torch::Tensor> anchors = anchors_.Generate(features);
  const int64_t n = features.front().size(0);
  const bool train = targets != nullptr;
  const int64_t pre_nms = train ? config_.rpn_pre_nms_train : config_.rpn_pre_nms_test;
  const int64_t post_nms = train ? config_.rpn_post_nms_train : config_.rpn_post_nms_test;

  RpnOutput out;
  {
    torch::NoGradGuard no_grad;
    for (int64_t b = 0; b < n; ++b) {
      std::vector<torch::Tensor> boxes, scores, levels;
      for (size_t l = 0; l < features.size(); ++l) {
        const torch::Tensor obj = logits[l][b].detach();
        const int64_t k = std::min<int64_t>(pre_nms, obj.numel());
        const auto [top, idx] = obj.topk(k);
        torch::Tensor box =
            DecodeBoxes(anchors[l].index_select(0, idx), deltas[l][b].detach().index_select(0, idx), kRpnBoxWeights);
        box = ClipBoxes(box, static_cast<double>(image_width), static_cast<double>(image_height));
        boxes.push_back(box);
        scores.push_back(top);
        levels.push_back(torch::full({k}, static_cast<int64_t>(l), torch::TensorOptions().dtype(torch::kInt64).device(box.device())));
      }
      torch::Tensor box = torch::cat(boxes), score = torch::cat(scores), level = torch::cat(levels);
      const torch::Tensor size_ok = ((box.select(1, 2) - box.select(1, 0)) >= config_.min_box_size) &
                                    ((box.select(1, 3) - box.select(1, 1)) >= config_.min_box_size);
      const torch::Tensor ok = torch::nonzero(size_ok).flatten();
      box = box.index_select(0, ok);
      score = score.index_select(0, ok);
      level = level.index_select(0, ok);
      // BatchedNms returns the kept boxes by decreasing score: the best `post_nms` over all levels.
      const torch::Tensor keep = BatchedNms(box, score, level, config_.rpn_nms_iou, post_nms);
      out.proposals.push_back(box.index_select(0, keep));
      out.candidates.push_back(box);
    }
  }
  if (!train) return out;

  GRASPKIT_CHECK_ARG(static_cast<int64_t>(targets->size()) == n, "RPN: expected ", n, " targets, got ",
                     targets->size());
  const torch::Tensor all_anchors = torch::cat(anchors);
  const torch::Tensor all_logits = torch::cat(logits, 1);  // N×A
  const torch::Tensor all_deltas = torch::cat(deltas, 1);  // N×A×4
  std::vector<torch::Tensor> sampled_logits, sampled_labels, pos_deltas, pos_targets;
  for (int64_t b = 0; b < n; ++b) {
    const GraspTargets& t = (*targets)[b];
    torch::Tensor matches;
    {
      torch::NoGradGuard no_grad;
      matches = Match(BoxIou(t.boxes, all_anchors), config_.rpn_fg_iou, config_.rpn_bg_iou, true);
    }
    const auto [pos, neg] = Sample(matches, config_.rpn_batch_per_image, config_.rpn_positive_fraction);
    const torch::Tensor idx = torch::cat({pos, neg});
    sampled_logits.push_back(all_logits[b].index_select(0, idx));
    sampled_labels.push_back(torch::cat({torch::ones({pos.numel()}, all_logits.options()),
                                         torch::zeros({neg.numel()}, all_logits.options())}));
    if (pos.numel() > 0) {
      pos_deltas.push_back(all_deltas[b].index_select(0, pos));
      pos_targets.push_back(EncodeBoxes(all_anchors.index_select(0, pos),
                                        t.boxes.index_select(0, matches.index_select(0, pos)), kRpnBoxWeights));
    }
  }
  const torch::Tensor lg = torch::cat(sampled_logits), lb = torch::cat(sampled_labels);
  const double count = std::max<int64_t>(1, lg.numel());
  out.loss_objectness = F::binary_cross_entropy_with_logits(lg, lb);
  out.loss_box = pos_deltas.empty() ? all_deltas.sum() * 0.0
                                    : SmoothL1Sum(torch::cat(pos_deltas), torch::cat(pos_targets)) / count;
  return out;
}

// ---------------------------------------------------------------- grasp head

GraspHeadImpl::GraspHeadImpl(int64_t channels, int64_t roi_size, int64_t hidden, int64_t angle_bins) {
  fc1_ = register_module("fc1", FastConv2d(channels, hidden, roi_size));
  fc2_ = register_module("fc2", FastConv2d(hidden, hidden, 1));
  cls_ = register_module("cls", FastConv2d(hidden, angle_bins + 1, 1));
  reg_ = register_module("reg", FastConv2d(hidden, 4, 1));
  torch::NoGradGuard no_grad;
  nn::init::normal_(cls_->weight, 0.0, 0.01);
  nn::init::zeros_(cls_->bias);
  nn::init::normal_(reg_->weight, 0.0, 0.001);
  nn::init::zeros_(reg_->bias);
}

std::pair<torch::Tensor, torch::Tensor> GraspHeadImpl::forward(const torch::Tensor& pooled) {
  torch::Tensor x = torch::relu(fc1_(pooled));  // K×hidden×1×1
  x = torch::relu(fc2_(x));
  return {cls_(x).flatten(1), reg_(x).flatten(1)};
}

// ---------------------------------------------------------------- the detector

GraspTargets GraspsToTargets(const std::vector<Grasp>& grasps, int angle_bins, torch::Device device) {
  std::vector<float> boxes;
  std::vector<int64_t> labels;
  for (const Grasp& g : grasps) {
    if (!g.IsFinite()) continue;
    boxes.insert(boxes.end(), {static_cast<float>(g.x - g.w / 2), static_cast<float>(g.y - g.h / 2),
                               static_cast<float>(g.x + g.w / 2), static_cast<float>(g.y + g.h / 2)});
    labels.push_back(AngleToBin(g.theta, angle_bins) + 1);
  }
  GraspTargets t;
  t.boxes = torch::tensor(boxes, torch::kFloat32).view({-1, 4}).to(device);
  t.labels = torch::tensor(labels, torch::kInt64).to(device);
  return t;
}

std::vector<Grasp> DetectionsToGrasps(const RawDetections& d, int angle_bins) {
  const torch::Tensor boxes = d.boxes.to(torch::kCPU, torch::kFloat64).contiguous();
  const torch::Tensor scores = d.scores.to(torch::kCPU, torch::kFloat64).contiguous();
  const torch::Tensor bins = d.bins.to(torch::kCPU, torch::kInt64).contiguous();
  std::vector<Grasp> out;
  for (int64_t i = 0; i < boxes.size(0); ++i) {
    const double* b = boxes.data_ptr<double>() + 4 * i;
    Grasp g;
    g.x = 0.5 * (b[0] + b[2]);
    g.y = 0.5 * (b[1] + b[3]);
    g.w = b[2] - b[0];
    g.h = b[3] - b[1];
    g.theta = BinToAngle(static_cast<int>(bins.data_ptr<int64_t>()[i]), angle_bins);
    g.score = scores.data_ptr<double>()[i];
    out.push_back(g);
  }
  return out;
}

GraspRcnnImpl::GraspRcnnImpl(const ModelConfig& config) : config_(config) {
  config.Validate();
  backbone_ = register_module("backbone", ResNet(ResNetOptions{config.backbone_depth, config.backbone_width, 0}));
  PyramidOptions p;
  p.kind = config.pyramid;
  p.in_channels = backbone_->out_channels();
  p.channels = config.pyramid_channels;
  p.attention_channels = config.attention_channels;
  pyramid_ = register_module("pyramid", FeaturePyramid(p));
  rpn_ = register_module("rpn", RegionProposalNetwork(config, config.pyramid_channels));
  head_ = register_module("head", GraspHead(config.pyramid_channels, config.roi_size, config.head_hidden,
                                            config.angle_bins));
  if (config.segmentation_channels > 0) {
    segmentation_ = register_module("segmentation", SegmentationHead(config.pyramid_channels, config.segmentation_channels));
  }
  if (config.center_channels > 0) {
    const int64_t own = config.center_backbone_channels;
    if (own > 0) center_backbone_ = register_module("center_backbone", CenterBackbone(own));
    center_ = register_module("center", CenterHead(own > 0 ? own : config.pyramid_channels, config.center_channels));
  }
}

CenterMaps GraspRcnnImpl::CenterForward(const torch::Tensor& images, const PyramidFeatures& f) {
  return center_(center_backbone_.is_empty() ? f.maps[0] : center_backbone_(images));
}

PyramidFeatures GraspRcnnImpl::Features(const torch::Tensor& images) {
  GRASPKIT_CHECK_ARG(images.dim() == 4 && images.size(1) == 3, "GraspRcnn: expected images N×3×H×W, got ",
                     images.sizes());
  return {pyramid_(backbone_(images)), FeaturePyramidImpl::Strides()};
}

torch::Tensor GraspRcnnImpl::Pool(const PyramidFeatures& f, const std::vector<torch::Tensor>& boxes) {
  std::vector<torch::Tensor> rois;
  for (size_t b = 0; b < boxes.size(); ++b) {
    torch::Tensor region = boxes[b];
    if (config_.roi_context > 0) {
      // A square around the centre, side roi_context × the longer side (see ModelConfig).
      const torch::Tensor cx = 0.5 * (region.select(1, 0) + region.select(1, 2));
      const torch::Tensor cy = 0.5 * (region.select(1, 1) + region.select(1, 3));
      const torch::Tensor half = 0.5 * config_.roi_context *
                                 torch::max(region.select(1, 2) - region.select(1, 0), region.select(1, 3) - region.select(1, 1));
      region = torch::stack({cx - half, cy - half, cx + half, cy + half}, 1);
    }
    rois.push_back(torch::cat({torch::full({region.size(0), 1}, static_cast<double>(b), region.options()), region}, 1));
  }
  return MultiLevelRoiAlign(f.maps, f.strides, torch::cat(rois), config_.roi_size, config_.roi_sampling_ratio,
                            config_.roi_canonical_size);
}

GraspLosses GraspRcnnImpl::Losses(const torch::Tensor& images, const std::vector<GraspTargets>& targets,
                                  const std::vector<ObjectTargets>* objects) {
  GRASPKIT_CHECK_ARG(static_cast<int64_t>(targets.size()) == images.size(0), "GraspRcnn::Losses: expected ",
                     images.size(0), " targets, got ", targets.size());
  GRASPKIT_CHECK_ARG(objects == nullptr || static_cast<int64_t>(objects->size()) == images.size(0),
                     "GraspRcnn::Losses: expected ", images.size(0), " object targets, got ", objects ? objects->size() : 0);
  const PyramidFeatures f = Features(images);
  RpnOutput rpn = rpn_(f.maps, images.size(2), images.size(3), &targets);

  // Sample proposals (+ the ground-truth boxes themselves) for the head.
  std::vector<torch::Tensor> boxes, labels, box_targets;
  {
    torch::NoGradGuard no_grad;
    for (size_t b = 0; b < targets.size(); ++b) {
      const GraspTargets& t = targets[b];
      const torch::Tensor candidates = torch::cat({rpn.proposals[b], t.boxes});
      const torch::Tensor iou = BoxIou(t.boxes, candidates);
      const torch::Tensor matches = Match(iou, config_.head_fg_iou, config_.head_fg_iou, false);
      const auto [pos, neg] = Sample(matches, config_.head_batch_per_image, config_.head_positive_fraction);
      const torch::Tensor idx = torch::cat({pos, neg});
      boxes.push_back(candidates.index_select(0, idx));
      torch::Tensor lab = torch::zeros({idx.numel()}, torch::TensorOptions().dtype(torch::kInt64).device(images.device()));
      torch::Tensor reg = torch::zeros({idx.numel(), 4}, images.options());
      if (pos.numel() > 0) {
        const torch::Tensor gt = matches.index_select(0, pos);
        lab.narrow(0, 0, pos.numel()).copy_(t.labels.index_select(0, gt));
        reg.narrow(0, 0, pos.numel())
            .copy_(EncodeBoxes(candidates.index_select(0, pos), t.boxes.index_select(0, gt), kHeadBoxWeights));
      }
      labels.push_back(lab);
      box_targets.push_back(reg);
    }
  }
  const auto [logits, deltas] = head_(Pool(f, boxes));
  const torch::Tensor label = torch::cat(labels), target = torch::cat(box_targets);
  const torch::Tensor pos = torch::nonzero(label > 0).flatten();
  GraspLosses losses;
  losses.rpn_objectness = rpn.loss_objectness;
  losses.rpn_box = rpn.loss_box;
  losses.head_class = label.numel() == 0 ? logits.sum() * 0.0 : F::cross_entropy(logits, label);
  const double count = std::max<int64_t>(1, label.numel());
  losses.head_box = pos.numel() == 0 ? deltas.sum() * 0.0
                                     : SmoothL1Sum(deltas.index_select(0, pos), target.index_select(0, pos)) / count;
  losses.segmentation = torch::zeros({}, images.options());
  losses.center = torch::zeros({}, images.options());
  std::vector<int64_t> with_mask;
  if (objects) {
    for (size_t b = 0; b < objects->size(); ++b) {
      if ((*objects)[b].has_mask) with_mask.push_back(static_cast<int64_t>(b));
    }
  }
  if (with_mask.empty()) {
    // Keep the heads in the graph (zero gradient) so every parameter has a gradient every step.
    if (has_segmentation()) losses.segmentation = segmentation_(f.maps[1]).sum() * 0.0;
    if (has_center()) {
      const CenterMaps m = CenterForward(images, f);
      losses.center = (m.heatmap.sum() + m.size.sum() + m.offset.sum() + m.angle.sum()) * 0.0;
    }
    return losses;
  }
  const torch::Tensor sel = torch::tensor(with_mask, torch::kInt64).to(images.device());
  if (has_segmentation()) {
    const torch::Tensor logits = F::interpolate(segmentation_(f.maps[1].index_select(0, sel)),
                                                F::InterpolateFuncOptions()
                                                    .size(std::vector<int64_t>{images.size(2), images.size(3)})
                                                    .mode(torch::kBilinear)
                                                    .align_corners(false));
    std::vector<torch::Tensor> masks;
    for (int64_t b : with_mask) masks.push_back((*objects)[b].mask);
    const torch::Tensor target = torch::stack(masks).to(images.device());
    const torch::Tensor lg = logits.squeeze(1);
    // BCE plus the soft Dice loss of each image: objects are a few percent of the pixels, and BCE
    // alone lets the branch sit at "all background" for a long time.
    const torch::Tensor p = torch::sigmoid(lg);
    const torch::Tensor inter = (p * target).sum({1, 2}), sums = p.sum({1, 2}) + target.sum({1, 2});
    const torch::Tensor dice = 1.0 - (2.0 * inter + 1.0) / (sums + 1.0);
    losses.segmentation = F::binary_cross_entropy_with_logits(lg, target) + dice.mean();
  }
  if (has_center()) {
    const CenterMaps m = CenterForward(images, f);
    torch::Tensor sum = torch::zeros({}, images.options());
    for (int64_t b : with_mask) sum = sum + CenterLoss(m, b, (*objects)[b].boxes, f.strides[0]);
    losses.center = sum / static_cast<double>(with_mask.size());
  }
  return losses;
}

std::vector<RawDetections> GraspRcnnImpl::Detect(const torch::Tensor& images, std::vector<DetectionStages>* stages) {
  const PyramidFeatures f = Features(images);
  const RpnOutput rpn = rpn_(f.maps, images.size(2), images.size(3), nullptr);
  // Pad every image's proposals to the same count (repeating the last): the head then always sees
  // the same batch shape, so oneDNN reuses its compiled primitives instead of building new ones
  // for every proposal count.
  std::vector<torch::Tensor> padded;
  for (const torch::Tensor& p : rpn.proposals) {
    const int64_t k = p.size(0), target = config_.rpn_post_nms_test;
    padded.push_back(k > 0 && k < target ? torch::cat({p, p.narrow(0, k - 1, 1).expand({target - k, 4})}) : p);
  }
  const auto [logits, deltas] = head_(Pool(f, padded));
  const torch::Tensor prob = torch::softmax(logits, 1);
  std::vector<RawDetections> out;
  int64_t start = 0;
  const int64_t bins = config_.angle_bins;
  for (size_t b = 0; b < rpn.proposals.size(); ++b) {
    const torch::Tensor& proposals = rpn.proposals[b];
    const int64_t k = proposals.size(0);
    RawDetections d;
    const torch::Tensor p = prob.narrow(0, start, k).narrow(1, 1, bins);  // K×bins, background dropped
    const torch::Tensor head_deltas = deltas.narrow(0, start, k);
    const torch::Tensor box = ClipBoxes(DecodeBoxes(proposals, head_deltas, kHeadBoxWeights),
                                        static_cast<double>(images.size(3)), static_cast<double>(images.size(2)));
    start += padded[b].size(0);
    // Candidates: every (proposal, angle class) pair above the threshold and wide enough.
    const torch::Tensor flat = p.reshape({-1});
    const torch::Tensor cand = torch::nonzero(flat > config_.head_score_threshold).flatten();
    const torch::Tensor prop = torch::div(cand, bins, "floor");
    const torch::Tensor cls = cand - prop * bins;
    const torch::Tensor cboxes = box.index_select(0, prop);
    const torch::Tensor wide = ((cboxes.select(1, 2) - cboxes.select(1, 0)) >= config_.min_box_size) &
                               ((cboxes.select(1, 3) - cboxes.select(1, 1)) >= config_.min_box_size);
    const torch::Tensor ok = torch::nonzero(wide).flatten();
    const torch::Tensor cand_boxes = cboxes.index_select(0, ok);
    const torch::Tensor cand_scores = flat.index_select(0, cand).index_select(0, ok);
    const torch::Tensor cand_bins = cls.index_select(0, ok);
    const torch::Tensor keep =
        BatchedNms(cand_boxes, cand_scores, cand_bins, config_.head_nms_iou, config_.detections_per_image);
    d.boxes = cand_boxes.index_select(0, keep);
    d.scores = cand_scores.index_select(0, keep);
    d.bins = cand_bins.index_select(0, keep);
    out.push_back(d);
    if (stages) {
      DetectionStages st;
      st.rpn_candidates = rpn.candidates[b];
      st.proposals = proposals;
      st.head_deltas = head_deltas;
      st.head_boxes = box;
      st.candidate_boxes = cand_boxes;
      st.candidate_scores = cand_scores;
      st.candidate_bins = cand_bins;
      st.kept = keep;
      stages->push_back(st);
    }
  }
  if (has_segmentation()) {
    const torch::Tensor logits = F::interpolate(segmentation_(f.maps[1]),
                                                F::InterpolateFuncOptions()
                                                    .size(std::vector<int64_t>{images.size(2), images.size(3)})
                                                    .mode(torch::kBilinear)
                                                    .align_corners(false));
    for (size_t b = 0; b < out.size(); ++b) out[b].object_logits = logits[static_cast<int64_t>(b)][0];
  }
  if (has_center()) {
    const CenterMaps m = CenterForward(images, f);
    for (size_t b = 0; b < out.size(); ++b) {
      out[b].object_boxes = DecodeCenterMaps(m, static_cast<int64_t>(b), f.strides[0], config_.center_score_threshold,
                                             config_.center_max_objects);
    }
  }
  return out;
}

}  // namespace graspkit::nets
