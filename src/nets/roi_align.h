#pragma once
/// @file
/// RoIAlign (He et al., Mask R-CNN 2017) on torch ops, differentiable with respect to the
/// features, and its multi-level form over the pyramid (FPN eq 1). Semantics of torchvision's
/// `roi_align(..., aligned=True)` with a fixed sampling ratio: pixel centres at half-integers,
/// `sampling_ratio²` bilinear samples averaged per bin, samples beyond one pixel outside the map
/// count as 0.

#include <vector>

#include <torch/types.h>

namespace graspkit::nets {

/// RoIAlign on one feature map.
/// @param features N×C×H×W.
/// @param rois K×5: (batch index, x1, y1, x2, y2) in input pixels.
/// @param spatial_scale feature pixels per input pixel (1/stride).
/// @return K×C×output_size×output_size.
/// @throws std::invalid_argument for bad shapes, output_size < 1 or sampling_ratio < 1.
torch::Tensor RoiAlign(const torch::Tensor& features, const torch::Tensor& rois, int output_size,
                       double spatial_scale, int sampling_ratio);

/// The pyramid level (0-based into `strides`) each RoI is pooled from:
/// k = floor(k_canonical + log2(sqrt(w·h) / canonical_size)), clamped to the available levels, where
/// k_canonical is the level of stride 16 (P4) — FPN eq 1 with our canonical size.
torch::Tensor AssignPyramidLevels(const torch::Tensor& rois, const std::vector<int>& strides,
                                  double canonical_size);

/// RoIAlign of every RoI from its assigned level. `features[i]` has stride `strides[i]`.
torch::Tensor MultiLevelRoiAlign(const std::vector<torch::Tensor>& features, const std::vector<int>& strides,
                                 const torch::Tensor& rois, int output_size, int sampling_ratio,
                                 double canonical_size);

}  // namespace graspkit::nets
