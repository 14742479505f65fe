#include "graspkit/data/splits.h"

#include <algorithm>
#include <map>
#include <random>

#include "graspkit/core/error.h"

namespace graspkit {

SplitKind ParseSplitKind(const std::string& name) {
  if (name == "image") return SplitKind::kImageWise;
  if (name == "object") return SplitKind::kObjectWise;
  throw std::invalid_argument("unknown split \"" + name + "\", expected image or object");
}

std::string ToString(SplitKind kind) { return kind == SplitKind::kImageWise ? "image" : "object"; }

std::vector<Fold> MakeFolds(const std::vector<int>& ids, int k, SplitKind kind, std::uint64_t seed,
                            const std::vector<std::string>& sources) {
  GRASPKIT_CHECK_ARG(sources.empty() || sources.size() == ids.size(), "got ", sources.size(),
                     " sample sources for ", ids.size(), " sample ids");
  std::vector<int> unique = ids;
  std::sort(unique.begin(), unique.end());
  unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
  GRASPKIT_CHECK_ARG(k >= 2, "number of folds must be >= 2, got ", k);
  GRASPKIT_CHECK_ARG(k <= static_cast<int>(unique.size()), "number of folds (", k, ") exceeds the ",
                     unique.size(), " distinct image ids");
  std::map<int, int> fold_of_id;
  const int n = static_cast<int>(unique.size());
  if (kind == SplitKind::kImageWise) {
    // Fisher–Yates with the raw 64-bit engine: std::shuffle and the distributions are
    // implementation-defined, this is not.
    std::mt19937_64 rng(seed);
    for (int i = n - 1; i > 0; --i) std::swap(unique[i], unique[rng() % static_cast<std::uint64_t>(i + 1)]);
    for (int i = 0; i < n; ++i) fold_of_id[unique[i]] = i % k;
  } else {
    // Strata: an id belongs to the first source (in sample order) that holds it. Within each,
    // contiguous blocks of sorted ids whose sizes differ by at most one.
    std::map<int, int> stratum_of_id;
    std::map<std::string, int> stratum_of_source;
    for (size_t s = 0; s < ids.size(); ++s) {
      const int stratum = stratum_of_source
                              .emplace(sources.empty() ? "" : sources[s], static_cast<int>(stratum_of_source.size()))
                              .first->second;
      stratum_of_id.emplace(ids[s], stratum);  // keeps the first
    }
    std::map<int, std::vector<int>> strata;
    for (const int id : unique) strata[stratum_of_id.at(id)].push_back(id);  // stays sorted
    for (const auto& [key, members] : strata) {
      const long m = static_cast<long>(members.size());
      for (long i = 0; i < m; ++i) fold_of_id[members[i]] = static_cast<int>(i * k / m);
    }
  }
  std::vector<Fold> folds(k);
  for (int s = 0; s < static_cast<int>(ids.size()); ++s) {
    const int f = fold_of_id.at(ids[s]);
    for (int j = 0; j < k; ++j) (j == f ? folds[j].test : folds[j].train).push_back(s);
  }
  for (int j = 0; j < k; ++j)
    GRASPKIT_CHECK_ARG(!folds[j].test.empty(), "fold ", j + 1, " of ", k, " would have no test sample");
  return folds;
}

}  // namespace graspkit
