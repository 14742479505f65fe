#pragma once
/// @file
/// k-fold cross-validation splits of Cornell samples by image id (SPEC §5).
///
/// Samples that share an id (a full frame and its crop) always land on the same side.
/// - image-wise: ids shuffled with a seed, dealt round-robin into k folds;
/// - object-wise (approximation): ids sorted and cut into k contiguous blocks, since consecutive
///   Cornell ids mostly show the same object and the object ids are not available. With samples
///   from several sources (folders), each id belongs to the first source that holds it and the
///   blocks are cut within each source's ids, so that every fold gets its share of each kind of
///   image: the full frames here are ids 0100-0199 only, and plain blocks would test every full
///   frame in fold 1 with none of them in training — a format shift, not an object split. One
///   source gives plain blocks.

#include <cstdint>
#include <string>
#include <vector>

namespace graspkit {

/// One fold: indices into the sample list.
struct Fold {
  std::vector<int> train;
  std::vector<int> test;
};

enum class SplitKind { kImageWise, kObjectWise };

/// "image" | "object" → kind. @throws std::invalid_argument naming the value.
SplitKind ParseSplitKind(const std::string& name);
std::string ToString(SplitKind kind);

/// k folds over samples whose image ids are `ids` (one per sample, repeats allowed);
/// `sources`, when given, names each sample's source (one per sample) for the object-wise strata.
/// The seed only matters for the image-wise split; the result is the same on every platform.
/// @throws std::invalid_argument when k < 2, k exceeds the number of distinct ids, `sources` has
/// another length than `ids`, or a fold would have no test sample.
std::vector<Fold> MakeFolds(const std::vector<int>& ids, int k, SplitKind kind, std::uint64_t seed = 0,
                            const std::vector<std::string>& sources = {});

}  // namespace graspkit
