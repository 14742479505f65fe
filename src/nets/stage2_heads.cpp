// The stage-2 heads (stage2_heads.h): the ASPP segmentation branch, the R-CenterNet head with its
// losses and decoding, and the centre head's own backbone. Module and parameter names are those
// checkpoints hold: keep them as they are.
#include <algorithm>
#include <cmath>
#include <vector>

#include <torch/torch.h>

#include "nets/stage2_heads.h"

namespace graspkit::nets {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

namespace {

torch::nn::Sequential ConvBnRelu(int64_t in, int64_t out, int64_t kernel, int64_t dilation) {
  return torch::nn::Sequential(
      torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, kernel).padding(dilation * (kernel / 2)).dilation(dilation).bias(false)),
      torch::nn::BatchNorm2d(out), torch::nn::ReLU());
}

}  // namespace

SegmentationHeadImpl::SegmentationHeadImpl(int64_t in_channels, int64_t channels, std::vector<int64_t> rates) {
  branches_ = register_module("branches", torch::nn::ModuleList());
  branches_->push_back(ConvBnRelu(in_channels, channels, 1, 1));
  for (int64_t r : rates) branches_->push_back(ConvBnRelu(in_channels, channels, 3, r));
  // The image-pooling branch has no BN: a 1×1 map has one value per channel and image, and a
  // batch of one would have no variance to normalise.
  pool_conv_ = register_module("pool_conv", FastConv2d(in_channels, channels, 1));
  const int64_t concat = channels * static_cast<int64_t>(rates.size() + 2);
  project_ = register_module("project", FastConv2d(concat, channels, 1, 1, 0, false));
  project_bn_ = register_module("project_bn", torch::nn::BatchNorm2d(channels));
  refine_ = register_module("refine", FastConv2d(channels, channels, 3, 1, 1, false));
  refine_bn_ = register_module("refine_bn", torch::nn::BatchNorm2d(channels));
  logit_ = register_module("logit", FastConv2d(channels, 1, 1));
  torch::NoGradGuard no_grad;
  nn::init::normal_(logit_->weight, 0.0, 0.01);
  nn::init::constant_(logit_->bias, -1.0);  // most pixels are background
}

torch::Tensor SegmentationHeadImpl::forward(const torch::Tensor& x) {
  std::vector<torch::Tensor> parts;
  for (const auto& branch : *branches_) parts.push_back(branch->as<torch::nn::SequentialImpl>()->forward(x));
  const torch::Tensor pooled = torch::relu(pool_conv_(F::adaptive_avg_pool2d(x, F::AdaptiveAvgPool2dFuncOptions(1))));
  parts.push_back(pooled.expand({x.size(0), pooled.size(1), x.size(2), x.size(3)}));
  torch::Tensor y = torch::relu(project_bn_(project_(torch::cat(parts, 1))));
  y = torch::relu(refine_bn_(refine_(y)));
  return logit_(y);
}

namespace {

// A stride-2 3×3 convolution to `out` channels, then one residual block (two 3×3 with BN).
class DownStageImpl : public torch::nn::Module {
 public:
  DownStageImpl(int64_t in, int64_t out, bool residual) {
    down_ = register_module("down", FastConv2d(in, out, 3, 2, 1, false));
    down_bn_ = register_module("down_bn", torch::nn::BatchNorm2d(out));
    if (residual) {
      conv1_ = register_module("conv1", FastConv2d(out, out, 3, 1, 1, false));
      bn1_ = register_module("bn1", torch::nn::BatchNorm2d(out));
      conv2_ = register_module("conv2", FastConv2d(out, out, 3, 1, 1, false));
      bn2_ = register_module("bn2", torch::nn::BatchNorm2d(out));
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    const torch::Tensor y = torch::relu(down_bn_(down_(x)));
    if (conv1_.is_empty()) return y;
    return torch::relu(y + bn2_(conv2_(torch::relu(bn1_(conv1_(y))))));
  }

 private:
  FastConv2d down_{nullptr}, conv1_{nullptr}, conv2_{nullptr};
  torch::nn::BatchNorm2d down_bn_{nullptr}, bn1_{nullptr}, bn2_{nullptr};
};
TORCH_MODULE(DownStage);

}  // namespace

CenterBackboneImpl::CenterBackboneImpl(int64_t channels) {
  const int64_t c = channels, c2 = std::max<int64_t>(1, channels / 2), c4 = std::max<int64_t>(1, channels / 4);
  down_ = register_module("down", torch::nn::ModuleList());
  down_->push_back(DownStage(3, c4, false));   // stride 2
  down_->push_back(DownStage(c4, c2, true));   // 4
  down_->push_back(DownStage(c2, c, true));    // 8
  down_->push_back(DownStage(c, c, true));     // 16
  lateral_ = register_module("lateral", torch::nn::ModuleList());
  smooth_ = register_module("smooth", torch::nn::ModuleList());
  for (int64_t in : {c, c2}) {  // strides 8, 4
    lateral_->push_back(FastConv2d(in, c, 1));
    smooth_->push_back(torch::nn::Sequential(FastConv2d(c, c, 3, 1, 1, false), torch::nn::BatchNorm2d(c),
                                             torch::nn::ReLU()));
  }
}

torch::Tensor CenterBackboneImpl::forward(const torch::Tensor& images) {
  std::vector<torch::Tensor> levels;  // strides 2, 4, 8, 16
  torch::Tensor x = images;
  for (const auto& stage : *down_) {
    x = stage->as<DownStageImpl>()->forward(x);
    levels.push_back(x);
  }
  torch::Tensor top = levels[3];
  for (size_t i = 0; i < 2; ++i) {
    const torch::Tensor& skip = levels[2 - i];  // stride 8, then 4
    const torch::Tensor up = F::interpolate(
        top, F::InterpolateFuncOptions().size(std::vector<int64_t>{skip.size(2), skip.size(3)}).mode(torch::kNearest));
    top = smooth_[i]->as<torch::nn::SequentialImpl>()->forward(up + lateral_[i]->as<FastConv2dImpl>()->forward(skip));
  }
  return top;
}

CenterHeadImpl::CenterHeadImpl(int64_t in_channels, int64_t channels) {
  conv_ = register_module("conv", FastConv2d(in_channels, channels, 3, 1, 1, false));
  bn_ = register_module("bn", torch::nn::BatchNorm2d(channels));
  heat_ = register_module("heat", FastConv2d(channels, 1, 1));
  size_ = register_module("size", FastConv2d(channels, 2, 1));
  offset_ = register_module("offset", FastConv2d(channels, 2, 1));
  angle_ = register_module("angle", FastConv2d(channels, 2, 1));
  torch::NoGradGuard no_grad;
  for (auto* conv : {&heat_, &size_, &offset_, &angle_}) {
    nn::init::normal_((*conv)->weight, 0.0, 0.001);
    nn::init::zeros_((*conv)->bias);
  }
  nn::init::constant_(heat_->bias, -2.19);  // CenterNet: sigmoid = 0.1 at the start
  size_->bias.fill_(3.0);                   // e^3 ≈ 20 canvas px
  offset_->bias.fill_(0.5);
}

CenterMaps CenterHeadImpl::forward(const torch::Tensor& x) {
  const torch::Tensor t = torch::relu(bn_(conv_(x)));
  return {heat_(t), size_(t), offset_(t), angle_(t)};
}

torch::Tensor CenterFocalLoss(const torch::Tensor& logits, const torch::Tensor& target, int64_t centres) {
  const torch::Tensor p = torch::sigmoid(logits).clamp(1e-4, 1.0 - 1e-4);
  const torch::Tensor pos = (target >= 1.0 - 1e-6).to(p.dtype());
  const torch::Tensor pos_loss = torch::log(p) * torch::pow(1 - p, 2) * pos;
  const torch::Tensor neg_loss = torch::log(1 - p) * torch::pow(p, 2) * torch::pow(1 - target, 4) * (1 - pos);
  return -(pos_loss.sum() + neg_loss.sum()) / static_cast<double>(std::max<int64_t>(1, centres));
}

namespace {

// Where a canvas box falls on the grid: its cell, the offset within it, and the Gaussian's σ.
struct CentreCell {
  int64_t ix, iy;
  double dx, dy, sigma;
};

CentreCell CellOf(const RotatedBox& b, int stride, int64_t h, int64_t w) {
  const double cx = b.x / stride, cy = b.y / stride;
  CentreCell c;
  c.ix = std::clamp<int64_t>(static_cast<int64_t>(std::floor(cx)), 0, w - 1);
  c.iy = std::clamp<int64_t>(static_cast<int64_t>(std::floor(cy)), 0, h - 1);
  c.dx = cx - static_cast<double>(c.ix);
  c.dy = cy - static_cast<double>(c.iy);
  c.sigma = std::max(0.8, std::sqrt(std::max(1.0, b.w * b.h)) / stride / 6.0);
  return c;
}

}  // namespace

torch::Tensor CenterLoss(const CenterMaps& maps, int64_t b, const std::vector<RotatedBox>& boxes, int stride) {
  const int64_t h = maps.heatmap.size(2), w = maps.heatmap.size(3);
  const auto opts = maps.heatmap.options().requires_grad(false);
  torch::Tensor target = torch::zeros({h, w}, opts.device(torch::kCPU));
  std::vector<float> size_t_, offset_t, angle_t;
  std::vector<int64_t> index;
  {
    const torch::Tensor xs = torch::arange(w, target.options()).view({1, w});
    const torch::Tensor ys = torch::arange(h, target.options()).view({h, 1});
    for (const RotatedBox& box : boxes) {
      if (!box.IsFinite() || box.w < 1 || box.h < 1) continue;
      const CentreCell c = CellOf(box, stride, h, w);
      const torch::Tensor g = torch::exp(-((xs - static_cast<double>(c.ix)).pow(2) + (ys - static_cast<double>(c.iy)).pow(2)) /
                                         (2.0 * c.sigma * c.sigma));
      target = torch::max(target, g);
      // The long side and its direction (the box may come with either side as w).
      const bool w_long = box.w >= box.h;
      const double long_side = w_long ? box.w : box.h, short_side = w_long ? box.h : box.w;
      const double phi = w_long ? box.theta : box.theta + 3.14159265358979323846 / 2.0;
      size_t_.insert(size_t_.end(), {static_cast<float>(std::log(long_side)), static_cast<float>(std::log(short_side))});
      offset_t.insert(offset_t.end(), {static_cast<float>(c.dx), static_cast<float>(c.dy)});
      angle_t.insert(angle_t.end(), {static_cast<float>(std::cos(2 * phi)), static_cast<float>(std::sin(2 * phi))});
      index.push_back(c.iy * w + c.ix);
    }
  }
  const torch::Device device = maps.heatmap.device();
  const int64_t n = static_cast<int64_t>(index.size());
  torch::Tensor loss = CenterFocalLoss(maps.heatmap[b][0], target.to(device), n);
  if (n > 0) {
    const torch::Tensor idx = torch::tensor(index, torch::kInt64).to(device);
    auto gather = [&](const torch::Tensor& map) { return map[b].reshape({map.size(1), -1}).index_select(1, idx).t(); };
    auto l1 = [&](const torch::Tensor& pred, const std::vector<float>& t) {
      return F::l1_loss(pred, torch::tensor(t).view({n, 2}).to(device), F::L1LossFuncOptions().reduction(torch::kSum)) /
             static_cast<double>(n);
    };
    loss = loss + l1(gather(maps.size), size_t_) + l1(gather(maps.offset), offset_t) + l1(gather(maps.angle), angle_t);
  }
  return loss;
}

std::vector<RotatedBox> DecodeCenterMaps(const CenterMaps& maps, int64_t b, int stride, double threshold,
                                         int max_boxes) {
  const torch::Tensor heat = torch::sigmoid(maps.heatmap[b][0]).to(torch::kCPU, torch::kFloat32);  // h×w
  const int64_t w = heat.size(1);
  const torch::Tensor peak =
      std::get<0>(F::max_pool2d_with_indices(heat.unsqueeze(0).unsqueeze(0), F::MaxPool2dFuncOptions(3).stride(1).padding(1)))[0][0];
  const torch::Tensor flat = (heat * (heat == peak).to(heat.dtype())).reshape({-1});
  const int64_t k = std::min<int64_t>(max_boxes, flat.numel());
  const auto [scores, idx] = flat.topk(k);
  const torch::Tensor size = maps.size[b].to(torch::kCPU, torch::kFloat32).reshape({2, -1});
  const torch::Tensor offset = maps.offset[b].to(torch::kCPU, torch::kFloat32).reshape({2, -1});
  const torch::Tensor angle = maps.angle[b].to(torch::kCPU, torch::kFloat32).reshape({2, -1});
  std::vector<RotatedBox> out;
  for (int64_t i = 0; i < k; ++i) {
    const double s = scores[i].item<double>();
    if (s < threshold) break;
    const int64_t j = idx[i].item<int64_t>();
    RotatedBox box;
    box.x = (static_cast<double>(j % w) + offset[0][j].item<double>()) * stride;
    box.y = (static_cast<double>(j / w) + offset[1][j].item<double>()) * stride;
    box.w = std::exp(std::clamp(size[0][j].item<double>(), -2.0, 9.0));
    box.h = std::exp(std::clamp(size[1][j].item<double>(), -2.0, 9.0));
    double phi = 0.5 * std::atan2(angle[1][j].item<double>(), angle[0][j].item<double>());  // (−π/2, π/2]
    if (phi >= 3.14159265358979323846 / 2.0) phi -= 3.14159265358979323846;
    box.theta = phi;
    box.score = s;
    out.push_back(box);
  }
  return out;
}

}  // namespace graspkit::nets
