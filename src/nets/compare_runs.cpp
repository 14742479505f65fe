#include "graspkit/nets/compare_runs.h"


#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"

namespace graspkit::nets {

namespace fs = std::filesystem;

namespace {

// A finished fold's per-image scores, "folder/name" → IoU.
std::map<std::string, double> ScoresByImage(const fs::path& file) {
  std::map<std::string, double> scores;
  for (const ScoredImage& s : ReadFoldScores(file)) {
    const std::string key = s.folder + "/" + s.name;
    GRASPKIT_CHECK_DATA(scores.emplace(key, s.iou).second, file.string(), ": ", key, " is scored twice");
  }
  return scores;
}

}  // namespace

RunComparison CompareRuns(const fs::path& work_a, const fs::path& work_b) {
  RunComparison out;
  out.protocol_a = ReadProtocol(work_a);
  out.protocol_b = ReadProtocol(work_b);
  // Pairing needs the same images in the same folds; everything else may differ and is listed.
  for (const char* key : {"data", "split", "folds", "test_ids"}) {
    const nlohmann::json va = out.protocol_a.value(key, nlohmann::json()), vb = out.protocol_b.value(key, nlohmann::json());
    if (va != vb) {
      const JsonDifference d = JsonDifferences(va, vb).front();  // va != vb: there is one
      const std::string where = std::string(key) + (d.key.empty() ? "" : "/" + d.key);
      throw DataError("the two runs were not tested on the same images: " + where + " is " + d.AText() + " in " +
                      work_a.string() + ", " + d.BText() + " in " + work_b.string() +
                      " (a paired comparison needs the same data, --folds, --split and --seed)");
    }
  }
  out.folds = out.protocol_a.at("folds").get<int>();
  int finished_a = 0, finished_b = 0;
  for (int f = 0; f < out.folds; ++f) {
    // A fold file that is there but cannot be read (a folder) is an error, not an unfinished fold.
    const bool in_a = FoldResultExists(FoldResultPath(work_a, f));
    const bool in_b = FoldResultExists(FoldResultPath(work_b, f));
    finished_a += in_a;
    finished_b += in_b;
    if (in_a && in_b) out.folds_compared.push_back(f);
  }
  if (out.folds_compared.empty()) {
    throw DataError(internal::Concat("no fold is finished in both ", work_a.string(), " (", finished_a,
                                     " finished) and ", work_b.string(), " (", finished_b, ")"));
  }
  // Per threshold: per-fold and pooled correctness vectors, paired by image.
  std::map<std::string, std::vector<bool>> pooled_a, pooled_b;
  for (int f : out.folds_compared) {
    const std::map<std::string, double> sa = ScoresByImage(FoldResultPath(work_a, f));
    const std::map<std::string, double> sb = ScoresByImage(FoldResultPath(work_b, f));
    for (const auto& [key, iou] : sa) {
      if (!sb.count(key)) {
        throw DataError(internal::Concat("fold ", f, ": ", key, " is scored in ", work_a.string(), " but not in ",
                                         work_b.string()));
      }
    }
    if (sa.size() != sb.size()) {
      throw DataError(internal::Concat("fold ", f, ": ", work_b.string(), " scores ", sb.size(), " images, ",
                                       work_a.string(), " ", sa.size()));
    }
    if (sa.empty()) {
      throw DataError(internal::Concat("fold ", f, ": no scored image in ", FoldResultPath(work_a, f).string()));
    }
    for (double t : kReportedJaccardThresholds) {
      const std::string label = JaccardThresholdLabel(t);
      std::vector<bool> ca, cb;
      for (const auto& [key, iou] : sa) {
        ca.push_back(IsCorrectAt(iou, t));
        cb.push_back(IsCorrectAt(sb.at(key), t));
      }
      out.thresholds[label].per_fold.emplace_back(f, ComparePaired(ca, cb));
      pooled_a[label].insert(pooled_a[label].end(), ca.begin(), ca.end());
      pooled_b[label].insert(pooled_b[label].end(), cb.begin(), cb.end());
    }
  }
  for (const auto& [label, ca] : pooled_a) out.thresholds[label].pooled = ComparePaired(ca, pooled_b.at(label));
  out.protocol_differences = JsonDifferences(out.protocol_a, out.protocol_b);
  return out;
}

}  // namespace graspkit::nets
