#include "graspkit/data/splits.h"

#include <algorithm>
#include <set>
#include <string>
#include <vector>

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

std::vector<std::string> Sources() {
  std::vector<std::string> sources(100, "frames");
  sources.resize(200, "crops");
  return sources;
}

TEST(Splits, ObjectWiseBlocksAreCutWithinEachSource) {
  const auto ids = Ids();
  const auto sources = Sources();
  const auto folds = MakeFolds(ids, 5, SplitKind::kObjectWise, 0, sources);
  CheckPartition(ids, folds);
  // Ids 100..199 belong to "frames" (their first source), 300..349 to "crops": each fold tests 20
  // consecutive frame ids and 10 consecutive crop ids, so every fold has frames on both sides.
  for (const Fold& f : folds) {
    std::set<int> test_ids;
    int frames = 0;
    for (int s : f.test) {
      test_ids.insert(ids[s]);
      frames += sources[s] == "frames";
    }
    EXPECT_EQ(test_ids.size(), 30u);
    EXPECT_EQ(frames, 20);
  }
  std::vector<int> expected;
  for (int i = 100; i < 120; ++i) expected.push_back(i);
  for (int i = 300; i < 310; ++i) expected.push_back(i);
  std::set<int> first;
  for (int s : folds[0].test) first.insert(ids[s]);
  EXPECT_EQ(std::vector<int>(first.begin(), first.end()), expected);
  // Sources do not change the image-wise split.
  EXPECT_EQ(MakeFolds(ids, 5, SplitKind::kImageWise, 42, sources)[2].test,
            MakeFolds(ids, 5, SplitKind::kImageWise, 42)[2].test);
}

TEST(Splits, BadArguments) {
  EXPECT_THROW(MakeFolds({1, 2, 3}, 2, SplitKind::kObjectWise, 0, {"a", "b"}), std::invalid_argument);
  // Two strata of one id each would both land in fold 1, leaving fold 2 empty.
  EXPECT_THROW(MakeFolds({1, 2}, 2, SplitKind::kObjectWise, 0, {"a", "b"}), std::invalid_argument);
  EXPECT_THROW(MakeFolds({1, 2, 3}, 1, SplitKind::kImageWise), std::invalid_argument);
  EXPECT_THROW(MakeFolds({1, 1, 2}, 3, SplitKind::kObjectWise), std::invalid_argument);
  EXPECT_THROW(ParseSplitKind("objects"), std::invalid_argument);
  EXPECT_EQ(ParseSplitKind("object"), SplitKind::kObjectWise);
}

}  // namespace
}  // namespace graspkit
