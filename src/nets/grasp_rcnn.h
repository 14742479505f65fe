#pragma once
/// @file
/// The stage-1 grasp detector of the paper (§2.1-§2.2, SPEC §3): ResNet backbone → FPN/AFPN →
/// RPN → RoIAlign → grasp head (18 angle classes + background, box regression).
///
/// More heads attach to the same pyramid: `Features()` returns the pyramid maps and their strides,
/// which the segmentation branch (ASPP, §2.3) and the R-CenterNet head (§2.4) of stage 2 take as
/// input, next to the RPN and grasp head used here.

#include <cstdint>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include "graspkit/core/grasp.h"
#include "nets/box_ops.h"
#include "nets/grasp_head.h"
#include "graspkit/nets/model_config.h"
#include "nets/pyramid.h"
#include "nets/resnet.h"
#include "nets/rpn.h"
#include "nets/stage2_heads.h"

namespace graspkit::nets {

/// The pyramid maps of a batch: maps[i] is N×C×(H/strides[i])×(W/strides[i]).
struct PyramidFeatures {
  std::vector<torch::Tensor> maps;
  std::vector<int> strides;
};

/// The training losses: stage 1's four (SPEC §3: RPN BCE + smooth L1, head CE + smooth L1) and
/// the stage-2 heads' two (zero without heads or masks).
struct GraspLosses {
  torch::Tensor rpn_objectness, rpn_box, head_class, head_box;
  torch::Tensor segmentation, center;
  /// The weighted sum that training minimises.
  torch::Tensor Total(double segmentation_weight = 1.0, double center_weight = 1.0) const {
    return rpn_objectness + rpn_box + head_class + head_box + segmentation_weight * segmentation +
           center_weight * center;
  }
};

/// Detections of one image on the canvas, ranked by score.
struct RawDetections {
  torch::Tensor boxes;   ///< D×4 (x1, y1, x2, y2), canvas px; the unrotated grasp rectangle.
  torch::Tensor scores;  ///< D, probability of the angle class.
  torch::Tensor bins;    ///< D int64, angle bin in [0, angle_bins).
  /// The segmentation branch's logits on the canvas, H×W (undefined without the branch).
  torch::Tensor object_logits;
  /// The R-CenterNet boxes on the canvas, ranked (empty without the head).
  std::vector<RotatedBox> object_boxes;
};

/// The delta weights of the RPN (on anchors) and of the grasp head (on proposals; Faster R-CNN's).
inline constexpr BoxCoderWeights kRpnBoxWeights{1.0, 1.0, 1.0, 1.0};
inline constexpr BoxCoderWeights kHeadBoxWeights{10.0, 10.0, 5.0, 5.0};

/// What Detect computed on its way to one image's detections (canvas px), for a diagnosis
/// (nets/diagnose.h): the RPN before and after its NMS, the head's regression per proposal, and
/// the grasp candidates before the per-angle-class NMS.
struct DetectionStages {
  torch::Tensor rpn_candidates;  ///< P×4: RpnOutput::candidates (before the RPN's NMS).
  torch::Tensor proposals;       ///< K×4: the proposals the head pooled, ranked by objectness.
  torch::Tensor head_deltas;     ///< K×4: the head's deltas per proposal (kHeadBoxWeights units).
  torch::Tensor head_boxes;      ///< K×4: the proposals moved by head_deltas, clipped.
  /// C×4 / C / C: every (proposal, angle bin) pair above head_score_threshold and min_box_size,
  /// before the NMS; the bin in [0, angle_bins).
  torch::Tensor candidate_boxes, candidate_scores, candidate_bins;
  /// Indices into the candidates of RawDetections' rows, in their order (the NMS's survivors).
  torch::Tensor kept;
};

/// Grasps (canvas px) → targets: box (x ± w/2, y ± h/2), label AngleToBin(θ) + 1.
GraspTargets GraspsToTargets(const std::vector<Grasp>& grasps, int angle_bins, torch::Device device);

/// Detections → grasps (canvas px): centre and size from the box, θ the bin's centre angle.
std::vector<Grasp> DetectionsToGrasps(const RawDetections& d, int angle_bins);

class GraspRcnnImpl : public torch::nn::Module {
 public:
  /// @throws std::invalid_argument when the config does not validate.
  explicit GraspRcnnImpl(const ModelConfig& config);

  /// Backbone + pyramid on normalised images N×3×H×W.
  PyramidFeatures Features(const torch::Tensor& images);

  /// Training losses for a batch (the module should be in train mode). `objects` (one per image,
  /// or null) feeds the stage-2 heads; images without a mask add nothing to their losses.
  /// @throws std::invalid_argument when there is not one target per image.
  GraspLosses Losses(const torch::Tensor& images, const std::vector<GraspTargets>& targets,
                     const std::vector<ObjectTargets>* objects = nullptr);

  /// Ranked detections per image. Call in eval mode under torch::NoGradGuard. With `stages`,
  /// one DetectionStages per image is appended to it.
  std::vector<RawDetections> Detect(const torch::Tensor& images, std::vector<DetectionStages>* stages = nullptr);

  const ModelConfig& config() const { return config_; }
  bool has_segmentation() const { return !segmentation_.is_empty(); }
  bool has_center() const { return !center_.is_empty(); }
  ResNet& backbone() { return backbone_; }
  FeaturePyramid& pyramid() { return pyramid_; }

 private:
  // Pools proposals (per image) from the pyramid: K×C×R×R, with their batch indices as rois K×5.
  torch::Tensor Pool(const PyramidFeatures& f, const std::vector<torch::Tensor>& boxes);

  ModelConfig config_;
  ResNet backbone_{nullptr};
  FeaturePyramid pyramid_{nullptr};
  RegionProposalNetwork rpn_{nullptr};
  GraspHead head_{nullptr};
  SegmentationHead segmentation_{nullptr};  // null when config.segmentation_channels == 0
  CenterHead center_{nullptr};              // null when config.center_channels == 0
  CenterBackbone center_backbone_{nullptr};  // null unless config.center_backbone_channels > 0
  // The R-CenterNet head's maps: on P2, or on its own backbone's map of the images.
  CenterMaps CenterForward(const torch::Tensor& images, const PyramidFeatures& f);
};
TORCH_MODULE(GraspRcnn);

}  // namespace graspkit::nets
