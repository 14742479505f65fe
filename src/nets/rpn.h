#pragma once
/// @file
/// The region proposal network of Faster R-CNN (Ren et al. 2015) over the pyramid levels (as in
/// FPN): anchors on every level, a shared 3×3 conv head with objectness and box deltas, proposal
/// decoding with per-level top-k and NMS, and the training loss (anchor matching, sampling,
/// BCE + smooth L1).

#include <cstdint>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include "graspkit/nets/model_config.h"

#include "nets/conv.h"

namespace graspkit::nets {

/// The ground truth of one image on the canvas: the unrotated grasp boxes (x ± w/2, y ± h/2) and
/// their angle classes (Chu et al. 2018).
struct GraspTargets {
  torch::Tensor boxes;   ///< G×4 float, (x1, y1, x2, y2) canvas px.
  torch::Tensor labels;  ///< G int64: angle bin + 1 (0 is background).
};

/// Anchors of every pyramid level.
class AnchorGenerator {
 public:
  /// @param sizes one sqrt(w·h) per level, px. @param ratios h/w. @param strides one per level.
  /// @throws std::invalid_argument when sizes and strides differ in length or a value is ≤ 0.
  AnchorGenerator(std::vector<double> sizes, std::vector<double> ratios, std::vector<int> strides);
  int64_t anchors_per_location() const { return static_cast<int64_t>(ratios_.size()); }
  /// Per level an (H·W·A)×4 tensor, ordered by row, column, anchor; anchor centres at
  /// ((x + ½)·stride, (y + ½)·stride).
  std::vector<torch::Tensor> Generate(const std::vector<torch::Tensor>& features) const;

 private:
  std::vector<double> sizes_, ratios_;
  std::vector<int> strides_;
};

/// The RPN's conv head, shared across levels.
class RpnHeadImpl : public torch::nn::Module {
 public:
  RpnHeadImpl(int64_t channels, int64_t anchors_per_location);
  /// Per level: objectness logits N×(H·W·A) and deltas N×(H·W·A)×4.
  std::pair<std::vector<torch::Tensor>, std::vector<torch::Tensor>> forward(const std::vector<torch::Tensor>& features);

 private:
  int64_t anchors_;
  FastConv2d conv_{nullptr}, cls_{nullptr}, reg_{nullptr};
};
TORCH_MODULE(RpnHead);

/// Proposals (per image, K×4 canvas px, detached) and, when training, the RPN losses.
struct RpnOutput {
  std::vector<torch::Tensor> proposals;
  /// Per image, the boxes the proposals were chosen from (every level's top anchors decoded,
  /// clipped and size-filtered), before the NMS: what a diagnosis compares with the proposals.
  std::vector<torch::Tensor> candidates;
  torch::Tensor loss_objectness;  ///< Mean BCE over the sampled anchors (undefined at inference).
  torch::Tensor loss_box;         ///< Smooth L1 over positives / sampled anchors.
};

class RegionProposalNetworkImpl : public torch::nn::Module {
 public:
  RegionProposalNetworkImpl(const ModelConfig& config, int64_t channels);
  /// @param targets the ground truth per image when training (losses computed), else nullptr.
  RpnOutput forward(const std::vector<torch::Tensor>& features, int64_t image_height, int64_t image_width,
                    const std::vector<GraspTargets>* targets);

 private:
  ModelConfig config_;
  AnchorGenerator anchors_;
  RpnHead head_{nullptr};
};
TORCH_MODULE(RegionProposalNetwork);

}  // namespace graspkit::nets
