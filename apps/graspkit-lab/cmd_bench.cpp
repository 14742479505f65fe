// graspkit-lab bench detect | train: timings printed as a table (or JSON). bench ik is
// apps/graspkit/cmd_bench_ik.cpp, bench serve cmd_bench_serve.cpp.
#include <memory>
#include <string>

#include "commands.h"
#include "graspkit/data/cornell.h"
#include "graspkit/nets/bench_detect.h"
#include "graspkit/nets/bench_train.h"
#include "graspkit/nets/inference_detector.h"
#include "graspkit/nets/model_lookup.h"
#include "nets_flags.h"

namespace graspkit::cli {
namespace {

void RegisterBenchDetect(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "detect", "Time grasp detection on a 640x480 image beside a plain ResNet-18 forward pass (same run, same threads)");
  struct Opts {
    std::string model, image;
    nets::DetectorOptions detector;
    InferenceFlags inference;  // --tta, --zoom
    nets::DetectBenchParams params;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped models/default.pt)");
  o->inference.AddLevers(cmd);
  cmd->add_option("--image", o->image, "RGB image (default: a seeded random 640x480 image)");
  cmd->add_option("--iterations", o->params.iterations, "Timed runs of each")->check(IntRange(1, 10000));
  cmd->add_option("--threads", o->detector.threads, "Threads (1 to 256)")->check(Threads());
  cmd->add_option("--device", o->detector.device, "cpu | cuda | cuda:N");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const cv::Mat image = o->image.empty() ? nets::DefaultBenchImage() : ReadRgbImage(o->image);
    const std::filesystem::path model = nets::ResolveModelPath(o->model);
    const nets::InferenceOptions inference = o->inference.Build(o->detector);
    auto detector = nets::CreateInferenceDetector(model, inference);
    if (!o->image.empty()) o->params.image_file = o->image;
    const nets::DetectBenchResult b = nets::BenchDetect(*detector, image, inference.detector, o->params);
    nlohmann::json j = nets::BenchDetectJson(b, model);
    j["tta"] = o->inference.tta;
    j["zoom"] = {{"mode", o->inference.zoom}};
    std::string text;
    if (o->inference.tta != "none" || o->inference.zoom != "none") {
      text = "detector: test-time augmentation " + o->inference.tta + ", zoom " + o->inference.zoom + "\n";
    }
    PrintReport(o->json, j, text + nets::FormatBenchDetectReport(b));
  });
}

void RegisterBenchTrain(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "train", "Time a training step (forward, backward, SGD) on a synthetic batch of 640x480 images");
  struct Opts {
    ModelFlags model;
    nets::TrainBenchParams params;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  o->model.Add(cmd);
  cmd->add_option("--iterations", o->params.iterations, "Timed steps (after one warm-up step)")->check(IntRange(1, 10000));
  cmd->add_option("--batch", o->params.batch, "Images per step")->check(PositiveInt());
  cmd->add_option("--threads", o->params.threads, "Threads (1 to 256)")->check(Threads());
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const nets::TrainBenchResult r = nets::BenchTrain(o->model.Build(), o->params);
    PrintReport(o->json, nets::BenchTrainJson(r), nets::FormatBenchTrainReport(r));
  });
}
}  // namespace

void RegisterBenchNets(CLI::App& bench) {
  RegisterBenchDetect(bench);
  RegisterBenchTrain(bench);
}

}  // namespace graspkit::cli
