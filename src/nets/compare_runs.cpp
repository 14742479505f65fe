#include "graspkit/nets/compare_runs.h"


#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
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

namespace {

nlohmann::json ComparisonJson(const PairedComparison& c) {
  return {{"images", c.n},           {"accuracy_a", c.accuracy_a}, {"accuracy_b", c.accuracy_b},
          {"difference", c.difference}, {"standard_error", c.standard_error}, {"both", c.both},
          {"only_a", c.only_a},      {"only_b", c.only_b},         {"neither", c.neither},
          {"p_value", c.p_value}};
}

void AppendRow(std::string& out, const std::string& label, const PairedComparison& c) {
  Appendf(&out, "%-6s %6d  %6.3f  %6.3f  %+6.1f  %5.1f  %6d  %6d  %6.2g\n", label.c_str(), c.n, c.accuracy_a,
          c.accuracy_b, 100 * c.difference, 100 * c.standard_error, c.only_a, c.only_b, c.p_value);
}

}  // namespace

nlohmann::json RunComparisonJson(const RunComparison& r, const std::string& work_a, const std::string& work_b) {
  nlohmann::json differences = nlohmann::json::array(), thresholds = nlohmann::json::object();
  for (const JsonDifference& d : r.protocol_differences) differences.push_back({{"key", d.key}, {"a", d.a}, {"b", d.b}});
  for (const auto& [label, t] : r.thresholds) {
    nlohmann::json per_fold = nlohmann::json::array();
    for (const auto& [f, fc] : t.per_fold) {
      per_fold.push_back(ComparisonJson(fc));
      per_fold.back()["fold"] = f;
    }
    thresholds[label] = ComparisonJson(t.pooled);
    thresholds[label]["per_fold"] = per_fold;
  }
  return {{"a", work_a},
          {"b", work_b},
          {"protocol_differences", differences},
          {"folds", r.folds},
          {"folds_compared", r.folds_compared},
          {"images", r.thresholds.empty() ? 0 : r.thresholds.begin()->second.pooled.n},
          {"thresholds", thresholds}};
}

std::string FormatRunComparison(const RunComparison& r, const std::string& work_a, const std::string& work_b) {
  std::string out = "A: " + work_a + "\nB: " + work_b + "\n";
  if (r.protocol_differences.empty()) {
    out += "the protocols are identical\n";
  } else {
    out += "the protocols differ in:";
    for (const JsonDifference& d : r.protocol_differences) {
      out += " " + d.key + " (A " + d.a.dump() + ", B " + d.b.dump() + ")";
    }
    out += "\n";
  }
  Appendf(&out,
          "folds compared: %zu of %d; A, B: top-1 accuracy; A-B and SE (its paired standard error) in points; "
          "only A / only B: images right for one run only; p: exact McNemar test, two-sided\n\n",
          r.folds_compared.size(), r.folds);
  const char* header = "%-6s %6s  %6s  %6s  %6s  %5s  %6s  %6s  %6s\n";
  out += "J > 0.25, by fold\n";
  Appendf(&out, header, "fold", "images", "A", "B", "A-B", "SE", "only A", "only B", "p");
  const ThresholdComparison& at25 = r.thresholds.at(JaccardThresholdLabel(0.25));
  for (const auto& [f, c] : at25.per_fold) AppendRow(out, std::to_string(f), c);
  AppendRow(out, "all", at25.pooled);
  out += "\npooled, by Jaccard threshold\n";
  Appendf(&out, header, "J >", "images", "A", "B", "A-B", "SE", "only A", "only B", "p");
  for (const auto& [label, t] : r.thresholds) AppendRow(out, label, t.pooled);
  return out;
}

}  // namespace graspkit::nets
