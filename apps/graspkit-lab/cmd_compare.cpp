// graspkit-lab compare A B: a paired comparison of two k-fold runs tested on the same images
// (nets::CompareRuns); misses WORK...: the fold files' miss classes pooled (nets::PoolMissClasses);
// folds-export WORK -o OUT: the fold files without the data set's ground truth.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/nets/compare_runs.h"
#include "graspkit/nets/fold_file.h"
#include "graspkit/nets/miss_table.h"

namespace graspkit::cli {

void RegisterCompare(CLI::App& app) {
  struct Opts {
    std::vector<std::string> works;
    std::string a, b, out;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* misses = app.add_subcommand("misses", "Miss classes of the top-1 grasps at J > 0.25, pooled over eval --folds work "
                                              "folders, per data folder");
  misses->add_option("WORK", o->works, "Work folders (an image scored in two of them counts twice)")->required();
  misses->add_flag("--json", o->json, "Print JSON");
  misses->callback([o] {
    const nets::MissTable t = nets::PoolMissClasses({o->works.begin(), o->works.end()});
    PrintReport(o->json, nets::MissTableJson(t), nets::FormatMissTable(t));
  });

  auto* exp = app.add_subcommand("folds-export", "Copy an eval --folds work folder's protocol and fold files without the "
                                                 "ground-truth rectangles, to publish them (no checkpoints)");
  exp->add_option("WORK", o->a, "Work folder of eval --folds")->required();
  exp->add_option("-o,--out", o->out, "Folder to write (new or empty; not WORK)")->required();
  exp->callback([o] {
    const int written = nets::ExportFoldsWithoutGroundTruth(o->a, o->out);
    const int folds = nets::ReadProtocol(o->a).at("folds").get<int>();
    std::printf("%s: protocol.json and %d of %d fold files, without ground truth\n", o->out.c_str(), written, folds);
  });

  auto* cmd = app.add_subcommand("compare", "Paired comparison of two eval --folds runs on the same test images: "
                                            "accuracy difference, its standard error and McNemar's exact test");
  cmd->add_option("A", o->a, "Work folder of the first run")->required();
  cmd->add_option("B", o->b, "Work folder of the second run")->required();
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const nets::RunComparison r = nets::CompareRuns(o->a, o->b);
    const std::string a = std::filesystem::path(o->a).string(), b = std::filesystem::path(o->b).string();
    PrintReport(o->json, nets::RunComparisonJson(r, a, b), nets::FormatRunComparison(r, a, b));
  });
}

}  // namespace graspkit::cli
