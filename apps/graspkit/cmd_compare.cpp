// graspkit compare A B: a paired comparison of two k-fold runs (graspkit eval --folds) tested on
// the same images — an ablation's verdict with its uncertainty. The comparison is
// nets::CompareRuns (no LibTorch); this file prints it. Beside it graspkit misses WORK...: the
// fold files' miss classes pooled (nets::PoolMissClasses); and graspkit folds-export WORK -o OUT:
// a copy of the fold files without the data set's ground truth (nets::WithoutGroundTruth).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "commands.h"
#include "graspkit/core/miss_class.h"
#include "graspkit/core/paired_test.h"
#include "graspkit/core/rectangle_metric.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/compare_runs.h"
#include "graspkit/nets/fold_file.h"
#include "graspkit/nets/miss_table.h"
#endif

namespace graspkit::cli {

#ifdef GRASPKIT_HAS_NETS
namespace {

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

void RegisterMisses(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "misses", "Miss classes of the top-1 grasps at J > 0.25 (no_grasp, wrong_place, angle_bin, size, other), "
                "pooled image by image over the finished folds of graspkit eval --folds work folders, per data folder");
  struct Opts {
    std::vector<std::string> works;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("WORK", o->works, "Work folders (an image scored in two of them counts twice)")->required();
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const nets::MissTable t = nets::PoolMissClasses({o->works.begin(), o->works.end()});
    if (o->json) {
      nlohmann::json per_folder = nlohmann::json::object();
      for (const auto& [folder, counts] : t.per_folder) {
        per_folder[folder] = {{"images", t.folder_images.at(folder)}, {"classes", nets::MissCountsToJson(counts)}};
      }
      nlohmann::json files = nlohmann::json::array();
      for (const auto& f : t.fold_files) files.push_back(f.string());
      PrintJson({{"images", t.images}, {"classes", nets::MissCountsToJson(t.all)}, {"per_folder", per_folder}, {"fold_files", files}});
      return;
    }
    std::printf("%zu fold files, %d images; count (share of the column's images)\n\n", t.fold_files.size(), t.images);
    std::printf("%-12s %14s", "class", "all");
    for (const auto& [folder, counts] : t.per_folder) std::printf(" %18s", folder.c_str());
    std::printf("\n");
    const auto cell = [](int n, int total) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%d (%.1f%%)", n, total > 0 ? 100.0 * n / total : 0.0);
      return std::string(buf);
    };
    for (MissClass c : kMissClasses) {
      std::printf("%-12s %14s", ToString(c).c_str(), cell(t.all.at(c), t.images).c_str());
      for (const auto& [folder, counts] : t.per_folder) {
        std::printf(" %18s", cell(counts.at(c), t.folder_images.at(folder)).c_str());
      }
      std::printf("\n");
    }
    std::printf("%-12s %14d", "images", t.images);
    for (const auto& [folder, counts] : t.per_folder) std::printf(" %18d", t.folder_images.at(folder));
    std::printf("\n");
  });
}

void RegisterFoldsExport(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "folds-export",
      "Copy a graspkit eval --folds work folder's protocol.json and finished fold files (foldK.json) into "
      "a new folder without the ground-truth rectangles (\"gt\" of each per_image entry: the data set's "
      "labels), to publish them; checkpoints are not copied. compare and misses read the copy; eval "
      "--misses draws no sheet from it");
  struct Opts {
    std::string work, out;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("WORK", o->work, "Work folder of graspkit eval --folds")->required();
  cmd->add_option("-o,--out", o->out, "Folder to write (new or empty; not WORK)")->required();
  cmd->callback([o] {
    namespace fs = std::filesystem;
    const fs::path work = o->work, out = o->out;
    const int folds = nets::ReadProtocol(work).at("folds").get<int>();
    std::error_code ec;
    if (fs::exists(out, ec) && fs::equivalent(out, work, ec)) {
      throw DataError("-o: " + out.string() + " is the work folder itself: export into another folder");
    }
    if (fs::is_directory(out, ec) && !fs::is_empty(out, ec)) {
      throw DataError("-o: " + out.string() + " is not empty: export into a new or empty folder");
    }
    // Everything is read and checked before anything is written.
    const std::string protocol = ReadFileToString(nets::ProtocolPath(work));
    std::vector<std::pair<int, nlohmann::json>> results;
    for (int f = 0; f < folds; ++f) {
      const fs::path file = nets::FoldResultPath(work, f);
      if (!nets::FoldResultExists(file)) continue;
      nlohmann::json result = nets::ReadFoldResult(file);
      if (result.contains("per_image")) nets::ReadPerImage(result.at("per_image"), file.string());
      results.emplace_back(f, nets::WithoutGroundTruth(std::move(result)));
    }
    if (results.empty()) throw DataError(work.string() + " has no finished fold (foldK.json) to export");
    PrepareOutputFolder("-o", out);
    WriteFileAtomic(nets::ProtocolPath(out), protocol);
    for (const auto& [f, result] : results) nets::WriteFoldResult(nets::FoldResultPath(out, f), result);
    std::printf("%s: protocol.json and %zu of %d fold files, without ground truth\n", out.string().c_str(),
                results.size(), folds);
  });
}

}  // namespace

void RegisterCompare(CLI::App& app) {
  RegisterMisses(app);
  RegisterFoldsExport(app);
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
    const nets::RunComparison r = nets::CompareRuns(o->a, o->b);
    const std::string work_a = std::filesystem::path(o->a).string(), work_b = std::filesystem::path(o->b).string();
    nlohmann::json differences = nlohmann::json::array();
    for (const nets::JsonDifference& d : r.protocol_differences) {
      differences.push_back({{"key", d.key}, {"a", d.a}, {"b", d.b}});
    }
    if (o->json) {
      nlohmann::json thresholds = nlohmann::json::object();
      for (const auto& [label, t] : r.thresholds) {
        nlohmann::json per_fold = nlohmann::json::array();
        for (const auto& [f, fc] : t.per_fold) {
          per_fold.push_back(ComparisonJson(fc));
          per_fold.back()["fold"] = f;
        }
        thresholds[label] = ComparisonJson(t.pooled);
        thresholds[label]["per_fold"] = per_fold;
      }
      PrintJson({{"a", work_a},
                 {"b", work_b},
                 {"protocol_differences", differences},
                 {"folds", r.folds},
                 {"folds_compared", r.folds_compared},
                 {"images", r.thresholds.begin()->second.pooled.n},
                 {"thresholds", thresholds}});
      return;
    }
    std::printf("A: %s\nB: %s\n", work_a.c_str(), work_b.c_str());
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
                r.folds_compared.size(), r.folds);
    const char* header = "%-6s %6s  %6s  %6s  %6s  %5s  %6s  %6s  %6s\n";
    std::printf("J > 0.25, by fold\n");
    std::printf(header, "fold", "images", "A", "B", "A-B", "SE", "only A", "only B", "p");
    const nets::ThresholdComparison& at25 = r.thresholds.at(JaccardThresholdLabel(0.25));
    for (const auto& [f, c] : at25.per_fold) PrintRow(std::to_string(f), c);
    PrintRow("all", at25.pooled);
    std::printf("\npooled, by Jaccard threshold\n");
    std::printf(header, "J >", "images", "A", "B", "A-B", "SE", "only A", "only B", "p");
    for (const auto& [label, t] : r.thresholds) PrintRow(label, t.pooled);
  });
}

#endif

}  // namespace graspkit::cli
