#include "graspkit/data/splits.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

namespace graspkit {
namespace {

std::vector<int> Ids() {
  // 100 full frames 100..199 plus crops of 100..149 and 300..349 (shared ids 100..149).
  std::vector<int> ids;
  for (int i = 100; i < 200; ++i) ids.push_back(i);
  for (int i = 100; i < 150; ++i) ids.push_back(i);
  for (int i = 300; i < 350; ++i) ids.push_back(i);
  return ids;
}

void CheckPartition(const std::vector<int>& ids, const std::vector<Fold>& folds) {
  std::vector<int> tested(ids.size(), 0);
  for (const Fold& f : folds) {
    std::set<int> train_ids, test_ids;
    for (int s : f.train) train_ids.insert(ids[s]);
    for (int s : f.test) {
      test_ids.insert(ids[s]);
      ++tested[s];
    }
    EXPECT_EQ(f.train.size() + f.test.size(), ids.size());
    for (int id : test_ids) EXPECT_EQ(train_ids.count(id), 0u) << "id " << id << " on both sides";
  }
  for (int t : tested) EXPECT_EQ(t, 1);
}

TEST(Splits, ImageWiseIsAPartitionBySeededId) {
  const auto ids = Ids();
  const auto folds = MakeFolds(ids, 5, SplitKind::kImageWise, 42);
  ASSERT_EQ(folds.size(), 5u);
  CheckPartition(ids, folds);
  EXPECT_EQ(folds[0].test, MakeFolds(ids, 5, SplitKind::kImageWise, 42)[0].test);
  EXPECT_NE(folds[0].test, MakeFolds(ids, 5, SplitKind::kImageWise, 43)[0].test);
}

TEST(Splits, ObjectWiseIsContiguousBlocks) {
  const auto ids = Ids();
  const auto folds = MakeFolds(ids, 5, SplitKind::kObjectWise);
  CheckPartition(ids, folds);
  // 150 distinct ids → blocks of 30 consecutive ids.
  std::set<int> first;
  for (int s : folds[0].test) first.insert(ids[s]);
  EXPECT_EQ(first.size(), 30u);
  EXPECT_EQ(*first.begin(), 100);
  EXPECT_EQ(*first.rbegin(), 129);
}

TEST(Splits, BadArguments) {
  EXPECT_THROW(MakeFolds({1, 2, 3}, 1, SplitKind::kImageWise), std::invalid_argument);
  EXPECT_THROW(MakeFolds({1, 1, 2}, 3, SplitKind::kObjectWise), std::invalid_argument);
  EXPECT_THROW(ParseSplitKind("objects"), std::invalid_argument);
  EXPECT_EQ(ParseSplitKind("object"), SplitKind::kObjectWise);
}

}  // namespace
}  // namespace graspkit
