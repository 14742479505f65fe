#pragma once
/// @file
/// The stage-2 heads on the shared pyramid (SPEC §3-§4):
/// - the segmentation branch (paper §2.3, Fig 3): ASPP (atrous spatial pyramid pooling, Chen et
///   al. 2017) on P3 → one logit per pixel, object vs background;
/// - the R-CenterNet head (paper §2.4): on P2, an object-centre heatmap, the box size, the centre
///   offset within its cell, and the box angle → one rotated box per object.
///
/// The angle is predicted as (cos 2φ, sin 2φ) of the long side's direction φ, and the size as
/// log(long side), log(short side) in canvas pixels: a rotated rectangle is the same box under
/// φ + π and under (w, h, φ) ↔ (h, w, φ + π/2), and this parameterisation is continuous across
/// both (R-CenterNet regresses the raw angle, whose ±90° wrap gives the loss a jump).

#include <cstdint>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/pimpl.h>

#include "graspkit/core/rotated_box.h"
#include "nets/conv.h"

namespace graspkit::nets {

/// ASPP on one pyramid level: a 1×1 branch, three 3×3 branches at dilations `rates`, and an
/// image-pooling branch, concatenated, projected to `channels`, refined by a 3×3 convolution,
/// then a 1×1 convolution to one logit. Every convolution but the last has BN + ReLU.
class SegmentationHeadImpl : public torch::nn::Module {
 public:
  SegmentationHeadImpl(int64_t in_channels, int64_t channels, std::vector<int64_t> rates = {2, 4, 6});
  /// N×C×h×w → N×1×h×w logits (same grid).
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::ModuleList branches_{nullptr};  // Sequential(conv, BN, ReLU) each
  FastConv2d pool_conv_{nullptr};
  torch::nn::BatchNorm2d pool_bn_{nullptr};
  FastConv2d project_{nullptr}, refine_{nullptr}, logit_{nullptr};
  torch::nn::BatchNorm2d project_bn_{nullptr}, refine_bn_{nullptr};
};
TORCH_MODULE(SegmentationHead);

/// The R-CenterNet maps of a batch, on the P2 grid (stride 4).
struct CenterMaps {
  torch::Tensor heatmap;  ///< N×1×h×w logits of "an object's centre is in this cell".
  torch::Tensor size;     ///< N×2×h×w: log long side, log short side (canvas px).
  torch::Tensor offset;   ///< N×2×h×w: the centre within its cell, in cells ([0, 1) when learnt).
  torch::Tensor angle;    ///< N×2×h×w: cos 2φ, sin 2φ of the long side's direction φ.
};

class CenterHeadImpl : public torch::nn::Module {
 public:
  CenterHeadImpl(int64_t in_channels, int64_t channels);
  CenterMaps forward(const torch::Tensor& x);

 private:
  FastConv2d conv_{nullptr}, heat_{nullptr}, size_{nullptr}, offset_{nullptr}, angle_{nullptr};
  torch::nn::BatchNorm2d bn_{nullptr};
};
TORCH_MODULE(CenterHead);

/// The R-CenterNet head's backbone of its own (ModelConfig::center_backbone_channels), for the
/// "small backbone of its own" of issue 12 item 4: the head then learns from the image alone and
/// its loss no longer reaches the shared features. A stem and three stride-2 stages (C/4, C/2, C,
/// C channels at strides 2, 4, 8, 16; each stage a stride-2 3×3 convolution and one residual
/// block, BN + ReLU throughout), then a top-down path (×2 nearest upsampling plus a 1×1 lateral,
/// each sum refined by a 3×3 convolution) back to stride 4: N×3×H×W → N×C×⌈H/4⌉×⌈W/4⌉, the grid
/// of P2. At stride 16 a cell sees about 100 canvas pixels, the size of a Cornell object.
class CenterBackboneImpl : public torch::nn::Module {
 public:
  explicit CenterBackboneImpl(int64_t channels);
  torch::Tensor forward(const torch::Tensor& images);

 private:
  torch::nn::ModuleList down_{nullptr};     // stem (stride 2) and the three stages
  torch::nn::ModuleList lateral_{nullptr};  // 1×1 of strides 8 and 4 to C
  torch::nn::ModuleList smooth_{nullptr};   // 3×3 after each sum
};
TORCH_MODULE(CenterBackbone);

/// One image's object targets on the canvas (from its instance masks after augmentation).
struct ObjectTargets {
  bool has_mask = false;      ///< False: this image adds no stage-2 loss.
  torch::Tensor mask;         ///< H×W float {0, 1} on the canvas (object vs background).
  std::vector<RotatedBox> boxes;  ///< One per instance, canvas px (cv::minAreaRect of its mask).
};

/// The stage-2 losses of a batch (zero tensors when no image has a mask or the head is absent).
struct Stage2Losses {
  torch::Tensor segmentation;  ///< Mean per-pixel BCE + mean soft Dice over the images with masks.
  torch::Tensor center;        ///< Focal heatmap loss + L1 of size, offset and angle at the centres.
};

/// Penalty-reduced focal loss of CenterNet (Zhou et al. 2019, α = 2, β = 4) on heatmap logits
/// N×1×h×w against Gaussian targets, summed and divided by the number of centres (at least 1).
torch::Tensor CenterFocalLoss(const torch::Tensor& logits, const torch::Tensor& target, int64_t centres);

/// The R-CenterNet loss of one image's maps (each 1×C×h×w) against its boxes on the canvas.
torch::Tensor CenterLoss(const CenterMaps& maps, int64_t batch_index, const std::vector<RotatedBox>& boxes,
                         int stride);

/// Decodes one image's maps into rotated boxes on the canvas: 3×3 max-pool peaks of the
/// sigmoid heatmap above `threshold`, at most `max_boxes`, ranked by score.
std::vector<RotatedBox> DecodeCenterMaps(const CenterMaps& maps, int64_t batch_index, int stride, double threshold,
                                         int max_boxes);

}  // namespace graspkit::nets
