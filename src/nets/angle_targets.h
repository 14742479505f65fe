#pragma once
// The grasp head's angle-class targets (private to graspkit::nets): one bin per positive proposal
// (its best ground truth's), or every bin of the ground truths it overlaps (multi-label).

#include <torch/types.h>

namespace graspkit::nets {

/// Soft class targets for the head's proposals, rows summing to 1 over `classes` (background 0,
/// angle bins 1..classes-1). `overlaps` is G×P (bool): ground truth g overlaps positive proposal p
/// at the foreground IoU; `labels` (G, int64) are the ground truths' classes. Row p puts equal
/// weight on the distinct classes of the ground truths that overlap p; `negatives` rows follow,
/// all background.
/// @pre every column of `overlaps` has a true entry (each positive matched some ground truth).
torch::Tensor MultiLabelAngleTargets(const torch::Tensor& overlaps, const torch::Tensor& labels, int64_t classes,
                                     int64_t negatives);

/// Cross-entropy against soft targets: mean over rows of −Σ_c q_c log softmax(logits)_c.
torch::Tensor SoftCrossEntropy(const torch::Tensor& logits, const torch::Tensor& targets);

}  // namespace graspkit::nets
