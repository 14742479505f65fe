// graspkit compare A B: a paired comparison of two k-fold runs (graspkit eval --folds) tested on
// the same images — an ablation's verdict with its uncertainty. No LibTorch here: it reads the
// work folders' protocol.json and foldK.json.
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/core/error.h"
#include "graspkit/core/paired_test.h"
#include "graspkit/core/rectangle_metric.h"

namespace graspkit::cli {
namespace {

namespace fs = std::filesystem;

nlohmann::json ReadProtocol(const fs::path& work) {
  std::error_code ec;
  if (!fs::is_directory(work, ec)) throw DataError(work.string() + " is not a folder");
  const fs::path file = work / "protocol.json";
  if (!fs::is_regular_file(file, ec)) {
    throw DataError(work.string() + " has no protocol.json: not a work folder of graspkit eval --folds");
  }
  const nlohmann::json protocol = ReadJsonFile(file);
  GRASPKIT_CHECK_DATA(protocol.is_object() && protocol.contains("folds") && protocol.at("folds").is_number_integer() &&
                          protocol.at("folds").get<int>() > 0,
                      file.string(), ": no \"folds\" count");
  return protocol;
}

fs::path FoldFile(const fs::path& work, int fold) { return work / ("fold" + std::to_string(fold) + ".json"); }

// A finished fold's per-image scores, "folder/name" → IoU.
std::map<std::string, double> ReadFoldScores(const fs::path& file) {
  const nlohmann::json result = ReadJsonFile(file);
  if (!result.is_object() || !result.contains("per_image")) {
    throw DataError(file.string() + " has no per-image scores (written before they were kept): run its graspkit "
                    "eval --folds command again with --rescore");
  }
  std::map<std::string, double> scores;
  for (const ScoredImage& s : ReadPerImage(result.at("per_image"), file.string())) {
    const std::string key = s.folder + "/" + s.name;
    GRASPKIT_CHECK_DATA(scores.emplace(key, s.iou).second, file.string(), ": ", key, " is scored twice");
  }
  return scores;
}

nlohmann::json ComparisonJson(const PairedComparison& c) {
  return {{"images", c.n},           {"accuracy_a", c.accuracy_a}, {"accuracy_b", c.accuracy_b},
          {"difference", c.difference}, {"standard_error", c.standard_error}, {"both", c.both},
          {"only_a", c.only_a},      {"only_b", c.only_b},         {"neither", c.neither},
          {"p_value", c.p_value}};
}

void PrintRow(const std::string& label, const PairedComparison& c) {
  std::printf("%-6s %6d  %6.3f  %6.3f  %+6.1f  %5.1f  %6d  %6d  %6.2g\n", label.c_str(), c.n, c.accuracy_a,
              c.accuracy_b, 100 * c.difference, 100 * c.standard_error, c.only_a, c.only_b, c.p_value);
}

}  // namespace

void RegisterCompare(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "compare",
      "Paired comparison of two k-fold runs on the same test images (graspkit eval --folds work folders): "
      "accuracy difference, its standard error and McNemar's exact test, per fold and pooled");
  struct Opts {
    std::string a, b;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("A", o->a, "Work folder of the first run")->required();
  cmd->add_option("B", o->b, "Work folder of the second run")->required();
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const fs::path work_a = o->a, work_b = o->b;
    const nlohmann::json protocol_a = ReadProtocol(work_a), protocol_b = ReadProtocol(work_b);
    // Pairing needs the same images in the same folds; everything else may differ and is listed.
    for (const char* key : {"data", "split", "folds", "test_ids"}) {
      const nlohmann::json va = protocol_a.value(key, nlohmann::json()), vb = protocol_b.value(key, nlohmann::json());
      if (va != vb) {
        const JsonDifference d = JsonDifferences(va, vb).front();  // va != vb: there is one
        const std::string where = std::string(key) + (d.key.empty() ? "" : "/" + d.key);
        throw DataError("the two runs were not tested on the same images: " + where + " is " + d.AText() + " in " +
                        work_a.string() + ", " + d.BText() + " in " + work_b.string() +
                        " (a paired comparison needs the same data, --folds, --split and --seed)");
      }
    }
    const int total_folds = protocol_a.at("folds").get<int>();
    std::vector<int> folds;
    int finished_a = 0, finished_b = 0;
    std::error_code ec;
    for (int f = 0; f < total_folds; ++f) {
      const bool in_a = fs::is_regular_file(FoldFile(work_a, f), ec);
      const bool in_b = fs::is_regular_file(FoldFile(work_b, f), ec);
      finished_a += in_a;
      finished_b += in_b;
      if (in_a && in_b) folds.push_back(f);
    }
    if (folds.empty()) {
      throw DataError(internal::Concat("no fold is finished in both ", work_a.string(), " (", finished_a,
                                       " finished) and ", work_b.string(), " (", finished_b, ")"));
    }
    // Per threshold: per-fold and pooled correctness vectors, paired by image.
    std::map<std::string, std::vector<bool>> pooled_a, pooled_b;
    std::map<std::string, std::vector<std::pair<int, PairedComparison>>> rows;
    for (int f : folds) {
      const std::map<std::string, double> sa = ReadFoldScores(FoldFile(work_a, f));
      const std::map<std::string, double> sb = ReadFoldScores(FoldFile(work_b, f));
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
        throw DataError(internal::Concat("fold ", f, ": no scored image in ", FoldFile(work_a, f).string()));
      }
      for (double t : kReportedJaccardThresholds) {
        const std::string label = JaccardThresholdLabel(t);
        std::vector<bool> ca, cb;
        for (const auto& [key, iou] : sa) {
          ca.push_back(IsCorrectAt(iou, t));
          cb.push_back(IsCorrectAt(sb.at(key), t));
        }
        const PairedComparison c = ComparePaired(ca, cb);
        rows[label].emplace_back(f, c);
        pooled_a[label].insert(pooled_a[label].end(), ca.begin(), ca.end());
        pooled_b[label].insert(pooled_b[label].end(), cb.begin(), cb.end());
      }
    }
    std::map<std::string, PairedComparison> pooled;
    for (const auto& [label, ca] : pooled_a) pooled[label] = ComparePaired(ca, pooled_b.at(label));
    nlohmann::json differences = nlohmann::json::array();
    for (const JsonDifference& d : JsonDifferences(protocol_a, protocol_b)) {
      differences.push_back({{"key", d.key}, {"a", d.a}, {"b", d.b}});
    }

    if (o->json) {
      nlohmann::json thresholds = nlohmann::json::object();
      for (const auto& [label, c] : pooled) {
        nlohmann::json per_fold = nlohmann::json::array();
        for (const auto& [f, fc] : rows.at(label)) {
          per_fold.push_back(ComparisonJson(fc));
          per_fold.back()["fold"] = f;
        }
        thresholds[label] = ComparisonJson(c);
        thresholds[label]["per_fold"] = per_fold;
      }
      PrintJson({{"a", work_a.string()},
                 {"b", work_b.string()},
                 {"protocol_differences", differences},
                 {"folds", total_folds},
                 {"folds_compared", folds},
                 {"images", pooled.begin()->second.n},
                 {"thresholds", thresholds}});
      return;
    }
    std::printf("A: %s\nB: %s\n", work_a.string().c_str(), work_b.string().c_str());
    if (differences.empty()) {
      std::printf("the protocols are identical\n");
    } else {
      std::printf("the protocols differ in:");
      for (const nlohmann::json& d : differences) {
        std::printf(" %s (A %s, B %s)", d.at("key").get<std::string>().c_str(), d.at("a").dump().c_str(),
                    d.at("b").dump().c_str());
      }
      std::printf("\n");
    }
    std::printf("folds compared: %zu of %d; A, B: top-1 accuracy; A-B and SE (its paired standard error) in points; "
                "only A / only B: images right for one run only; p: exact McNemar test, two-sided\n\n",
                folds.size(), total_folds);
    const char* header = "%-6s %6s  %6s  %6s  %6s  %5s  %6s  %6s  %6s\n";
    std::printf("J > 0.25, by fold\n");
    std::printf(header, "fold", "images", "A", "B", "A-B", "SE", "only A", "only B", "p");
    for (const auto& [f, c] : rows.at(JaccardThresholdLabel(0.25))) PrintRow(std::to_string(f), c);
    PrintRow("all", pooled.at(JaccardThresholdLabel(0.25)));
    std::printf("\npooled, by Jaccard threshold\n");
    std::printf(header, "J >", "images", "A", "B", "A-B", "SE", "only A", "only B", "p");
    for (const auto& [label, c] : pooled) PrintRow(label, c);
  });
}

}  // namespace graspkit::cli
