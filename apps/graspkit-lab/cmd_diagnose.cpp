// graspkit-lab diagnose --model M --data DIR...: where a trained detector loses its images
// (proposal recall, ranking and NMS, box regression), per folder (nets::DiagnoseDetector).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/nets/diagnose.h"
#include "graspkit/nets/model_lookup.h"

namespace graspkit::cli {

void RegisterDiagnose(CLI::App& app) {
  struct Opts {
    std::string model;
    std::vector<std::string> data, anchors;
    nets::DiagnoseOptions options;
    bool json = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("diagnose",
                                 "Where a detector loses its images: RPN recall of the ground-truth boxes, "
                                 "ranking and NMS, box regression, per data folder, on the canvas");
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped model)");
  cmd->add_option("--data", o->data, "Cornell folders, each reported apart")->required();
  cmd->add_option("--anchor-sizes", o->anchors,
                  "Also the ground truths' coverage by these anchors, \"P2,P3,P4,P5\" px "
                  "(repeatable; geometry only)");
  cmd->add_option("--max-images", o->options.max_images, "The first N images of each folder (default: all)")
      ->check(IntRange(0, 1000000));
  cmd->add_option("--proposals", o->options.proposals, "Proposals the head sees (default: the model's)")
      ->check(IntRange(0, 100000));
  cmd->add_option("--threads", o->options.threads, "LibTorch threads (default 1)")->check(Threads());
  cmd->add_option("--device", o->options.device, "cpu, cuda or cuda:N (default cpu)");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  cmd->callback([o] {
    for (std::string text : o->anchors) {
      std::replace(text.begin(), text.end(), ',', ' ');
      o->options.anchor_sizes.push_back(ParseNumbers(text, "--anchor-sizes", 4, "\"P2,P3,P4,P5\""));
    }
    const nets::DiagnoseProgress progress = [o](const std::string& folder, int done, int total) {
      if (!o->quiet && (done % 50 == 0 || done == total))
        std::fprintf(stderr, "%s: %d/%d\n", folder.c_str(), done, total);
    };
    const nets::Diagnosis d =
        nets::DiagnoseDetector(nets::ResolveModelPath(o->model), o->data, o->options, progress);
    PrintReport(o->json, nets::DiagnosisJson(d), nets::FormatDiagnosis(d));
  });
}

}  // namespace graspkit::cli
