// graspkit compare A B: a paired comparison of two k-fold runs (graspkit eval --folds) tested on
// the same images — an ablation's verdict with its uncertainty. No LibTorch here: it reads the
// work folders' protocol.json and foldK.json.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/core/error.h"
#include "graspkit/core/paired_test.h"
#include "graspkit/core/rectangle_metric.h"

namespace graspkit::cli {
namespace {

namespace fs = std::filesystem;

struct Run {
  fs::path work;
  nlohmann::json protocol;
  std::map<int, std::map<std::string, double>> iou;  // fold → "folder/name" → IoU
};

Run ReadRun(const fs::path& work) {
  Run run;
  run.work = work;
  std::error_code ec;
  if (!fs::is_directory(work, ec)) throw DataError(work.string() + " is not a folder");
  const fs::path protocol = work / "protocol.json";
  if (!fs::is_regular_file(protocol, ec)) {
    throw DataError(work.string() + " has no protocol.json: not a work folder of graspkit eval --folds");
  }
  run.protocol = ReadJsonFile(protocol);
  GRASPKIT_CHECK_DATA(run.protocol.is_object() && run.protocol.contains("folds") &&
                          run.protocol.at("folds").is_number_integer(),
                      protocol.string(), ": no \"folds\" count");
  const int folds = run.protocol.at("folds").get<int>();
  for (int f = 0; f < folds; ++f) {
    const fs::path file = work / ("fold" + std::to_string(f) + ".json");
    if (!fs::is_regular_file(file, ec)) continue;  // not finished yet
    const nlohmann::json result = ReadJsonFile(file);
    if (!result.contains("per_image")) {
      throw DataError(file.string() + " has no per-image scores (written before they were kept): run its graspkit "
                      "eval --folds command again with --rescore");
    }
    std::map<std::string, double>& scores = run.iou[f];
    for (const nlohmann::json& s : result.at("per_image")) {
      GRASPKIT_CHECK_DATA(s.is_object() && s.contains("folder") && s.contains("name") && s.contains("iou") &&
                              s.at("iou").is_number(),
                          file.string(), ": malformed per_image entry ", s.dump());
      const std::string key = s.at("folder").get<std::string>() + "/" + s.at("name").get<std::string>();
      GRASPKIT_CHECK_DATA(scores.emplace(key, s.at("iou").get<double>()).second, file.string(), ": ", key,
                          " is scored twice");
    }
  }
  return run;
}

// The protocol keys whose values differ (flattened JSON pointers without the leading '/').
nlohmann::json Differences(const nlohmann::json& a, const nlohmann::json& b) {
  const nlohmann::json fa = a.flatten(), fb = b.flatten();
  std::set<std::string> keys;
  for (const auto& [k, v] : fa.items()) keys.insert(k);
  for (const auto& [k, v] : fb.items()) keys.insert(k);
  nlohmann::json out = nlohmann::json::array();
  for (const std::string& k : keys) {
    const nlohmann::json va = fa.contains(k) ? fa.at(k) : nlohmann::json(nullptr);
    const nlohmann::json vb = fb.contains(k) ? fb.at(k) : nlohmann::json(nullptr);
    if (va != vb) out.push_back({{"key", k.substr(1)}, {"a", va}, {"b", vb}});
  }
  return out;
}

nlohmann::json ComparisonJson(const PairedComparison& c) {
  return {{"images", c.n},           {"accuracy_a", c.accuracy_a}, {"accuracy_b", c.accuracy_b},
          {"difference", c.difference}, {"standard_error", c.standard_error}, {"both", c.both},
          {"only_a", c.only_a},      {"only_b", c.only_b},         {"neither", c.neither},
          {"p_value", c.p_value}};
}

void PrintRow(const std::string& label, const PairedComparison& c) {
  std::printf("%-6s %6d  %6.3f  %6.3f  %+6.1f  %5.1f  %6d  %6d  %6.3f\n", label.c_str(), c.n, c.accuracy_a,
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
    const Run a = ReadRun(o->a), b = ReadRun(o->b);
    // Pairing needs the same images in the same folds; everything else may differ and is listed.
    for (const char* key : {"data", "split", "folds", "test_ids"}) {
      if (a.protocol.value(key, nlohmann::json()) != b.protocol.value(key, nlohmann::json())) {
        throw DataError(std::string("the two runs were not tested on the same images (their protocols differ in \"") +
                        key + "\"): a paired comparison needs the same data, --folds, --split and --seed");
      }
    }
    std::vector<int> folds;
    for (const auto& [f, scores] : a.iou) {
      if (b.iou.count(f)) folds.push_back(f);
    }
    if (folds.empty()) {
      throw DataError("no fold is finished in both " + a.work.string() + " (" + std::to_string(a.iou.size()) +
                      " finished) and " + b.work.string() + " (" + std::to_string(b.iou.size()) + ")");
    }
    // Per threshold: per-fold and pooled correctness vectors, paired by image.
    std::map<std::string, std::vector<bool>> pooled_a, pooled_b;
    std::map<std::string, nlohmann::json> per_fold;
    std::map<std::string, std::vector<std::pair<int, PairedComparison>>> rows;
    for (int f : folds) {
      const auto& sa = a.iou.at(f);
      const auto& sb = b.iou.at(f);
      for (const auto& [key, iou] : sa) {
        if (!sb.count(key)) {
          throw DataError(internal::Concat("fold ", f, ": ", key, " is scored in ", a.work.string(), " but not in ",
                                           b.work.string()));
        }
      }
      if (sa.size() != sb.size()) {
        throw DataError(internal::Concat("fold ", f, ": ", b.work.string(), " scores ", sb.size(), " images, ",
                                         a.work.string(), " ", sa.size()));
      }
      for (double t : kReportedJaccardThresholds) {
        const std::string label = JaccardThresholdLabel(t);
        std::vector<bool> ca, cb;
        for (const auto& [key, iou] : sa) {
          ca.push_back(iou > t);
          cb.push_back(sb.at(key) > t);
        }
        const PairedComparison c = ComparePaired(ca, cb);
        rows[label].emplace_back(f, c);
        nlohmann::json j = ComparisonJson(c);
        j["fold"] = f;
        per_fold[label].push_back(j);
        pooled_a[label].insert(pooled_a[label].end(), ca.begin(), ca.end());
        pooled_b[label].insert(pooled_b[label].end(), cb.begin(), cb.end());
      }
    }
    std::map<std::string, PairedComparison> pooled;
    for (const auto& [label, ca] : pooled_a) pooled[label] = ComparePaired(ca, pooled_b.at(label));
    const nlohmann::json differences = Differences(a.protocol, b.protocol);
    const int total_folds = a.protocol.at("folds").get<int>();

    if (o->json) {
      nlohmann::json thresholds = nlohmann::json::object();
      for (const auto& [label, c] : pooled) {
        thresholds[label] = ComparisonJson(c);
        thresholds[label]["per_fold"] = per_fold.at(label);
      }
      PrintJson({{"a", a.work.string()},
                 {"b", b.work.string()},
                 {"protocol_differences", differences},
                 {"folds", total_folds},
                 {"folds_compared", folds},
                 {"images", pooled.begin()->second.n},
                 {"thresholds", thresholds}});
      return;
    }
    std::printf("A: %s\nB: %s\n", a.work.string().c_str(), b.work.string().c_str());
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
    std::printf("folds compared: %zu of %d; accuracies in points are A - B, SE = paired standard error, p = exact "
                "McNemar test (two-sided)\n\n",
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
