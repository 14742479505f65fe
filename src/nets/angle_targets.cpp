// Multi-label angle targets for the grasp head (angle_targets.h).
#include "nets/angle_targets.h"

#include <torch/torch.h>

namespace graspkit::nets {

torch::Tensor MultiLabelAngleTargets(const torch::Tensor& overlaps, const torch::Tensor& labels, int64_t classes,
                                     int64_t negatives) {
  const auto opts = torch::TensorOptions().dtype(torch::kFloat32).device(labels.device());
  const int64_t p = overlaps.size(1);
  torch::Tensor q = torch::zeros({p + negatives, classes}, opts);
  if (p > 0) {
    const torch::Tensor one_hot = torch::one_hot(labels, classes).to(opts);           // G×C
    const torch::Tensor hits = overlaps.t().to(opts).mm(one_hot).clamp_max(1.0);       // P×C: distinct classes
    q.narrow(0, 0, p).copy_(hits / hits.sum(1, true).clamp_min(1.0));
  }
  if (negatives > 0) q.narrow(0, p, negatives).select(1, 0).fill_(1.0);
  return q;
}

torch::Tensor SoftCrossEntropy(const torch::Tensor& logits, const torch::Tensor& targets) {
  return -(targets * torch::log_softmax(logits, 1)).sum(1).mean();
}

}  // namespace graspkit::nets
