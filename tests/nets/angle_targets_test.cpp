// Multi-label angle targets of the grasp head (src/nets/angle_targets.h).
#include "nets/angle_targets.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace graspkit::nets {
namespace {

TEST(AngleTargets, EachPositiveSharesItsWeightOverTheDistinctClassesItOverlaps) {
  // Three ground truths: classes 2, 5 and 5 again; two positives and one negative.
  const torch::Tensor labels = torch::tensor({2, 5, 5}, torch::kInt64);
  const torch::Tensor overlaps = torch::tensor({1, 1, 1, 0, 1, 0}, torch::kBool).view({3, 2});  // G×P
  const torch::Tensor q = MultiLabelAngleTargets(overlaps, labels, 7, 1);
  ASSERT_EQ(q.size(0), 3);
  ASSERT_EQ(q.size(1), 7);
  // Positive 0 overlaps all three: classes 2 and 5, half each (5 counted once).
  EXPECT_FLOAT_EQ(q[0][2].item<float>(), 0.5f);
  EXPECT_FLOAT_EQ(q[0][5].item<float>(), 0.5f);
  // Positive 1 overlaps only ground truth 0: class 2 alone, as the one-bin target.
  EXPECT_FLOAT_EQ(q[1][2].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(q[1].sum().item<float>(), 1.0f);
  // The negative is background.
  EXPECT_FLOAT_EQ(q[2][0].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(q[2].sum().item<float>(), 1.0f);
}

TEST(AngleTargets, OneHotSoftTargetsGiveTheCrossEntropy) {
  torch::manual_seed(0);
  const torch::Tensor logits = torch::randn({4, 7});
  const torch::Tensor label = torch::tensor({0, 3, 6, 1}, torch::kInt64);
  const torch::Tensor q = torch::one_hot(label, 7).to(torch::kFloat32);
  EXPECT_NEAR(SoftCrossEntropy(logits, q).item<double>(),
              torch::nn::functional::cross_entropy(logits, label).item<double>(), 1e-6);
}

TEST(AngleTargets, NoPositivesIsAllBackground) {
  const torch::Tensor q = MultiLabelAngleTargets(torch::zeros({2, 0}, torch::kBool), torch::tensor({1, 2}, torch::kInt64), 4, 3);
  ASSERT_EQ(q.size(0), 3);
  EXPECT_FLOAT_EQ(q.select(1, 0).sum().item<float>(), 3.0f);
}

}  // namespace
}  // namespace graspkit::nets
