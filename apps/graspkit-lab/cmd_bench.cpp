// graspkit-lab bench ik | detect | train: timings printed as a table (or JSON).
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "graspkit/data/cornell.h"

#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/bench_detect.h"
#include "graspkit/nets/bench_train.h"
#include "graspkit/nets/inference_detector.h"
#include "graspkit/nets/model_lookup.h"
#include "nets_flags.h"
#endif

namespace graspkit::cli {

void RegisterBenchIk(CLI::App& bench);  // apps/graspkit/cmd_bench_ik.cpp
void RegisterUnbuilt(CLI::App& parent, const std::string& name);  // nets_flags.cpp, without the nets layer
void RegisterBenchServe(CLI::App& bench);  // cmd_bench_serve.cpp

namespace {

#ifdef GRASPKIT_HAS_NETS
void RegisterBenchDetect(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "detect", "Time grasp detection on a 640x480 image beside a plain ResNet-18 forward pass (same run, same threads)");
  struct Opts {
    std::string model, image, device = "cpu", tta = "none";
    int iterations = 20, threads = 2;
    bool json = false;
    ZoomFlags zoom;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped models/default.pt)");
  cmd->add_option("--tta", o->tta, "Test-time augmentation: none or flips")->check(CLI::IsMember({"none", "flips"}));
  o->zoom.Add(cmd);
  cmd->add_option("--image", o->image, "RGB image (default: a seeded random 640x480 image)");
  cmd->add_option("--iterations", o->iterations, "Timed runs of each")->check(IntRange(1, 10000));
  cmd->add_option("--threads", o->threads, "Threads (1 to 256)")->check(Threads());
  cmd->add_option("--device", o->device, "cpu | cuda | cuda:N");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const cv::Mat image = o->image.empty() ? nets::DefaultBenchImage() : ReadRgbImage(o->image);
    const std::filesystem::path model = nets::ResolveModelPath(o->model);
    nets::InferenceOptions inference;
    inference.zoom = o->zoom.Build();
    inference.detector = Options(o->device, o->threads);
    inference.tta = nets::ParseTtaMode(o->tta);
    auto detector = nets::CreateInferenceDetector(model, inference);
    nets::DetectBenchParams params;
    params.iterations = o->iterations;
    if (!o->image.empty()) params.image_file = o->image;
    const nets::DetectBenchResult b = nets::BenchDetect(*detector, image, inference.detector, params);
    if (o->json) {
      nlohmann::json j = nets::BenchDetectJson(b, model);
      j["tta"] = o->tta;
      j["zoom"] = {{"mode", o->zoom.mode}};
      PrintJson(j);
      return;
    }
    if (o->tta != "none" || o->zoom.mode != "none") {
      std::printf("detector: test-time augmentation %s, zoom %s\n", o->tta.c_str(), o->zoom.mode.c_str());
    }
    std::printf("%s", nets::FormatBenchDetectReport(b).c_str());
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
    if (o->json) {
      PrintJson(nets::BenchTrainJson(r));
    } else {
      std::printf("%s", nets::FormatBenchTrainReport(r).c_str());
    }
  });
}
#else
void RegisterBenchDetect(CLI::App& bench) { RegisterUnbuilt(bench, "detect"); }
void RegisterBenchTrain(CLI::App& bench) { RegisterUnbuilt(bench, "train"); }
#endif

}  // namespace

void RegisterBench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks that print a table (or JSON with --json)");
  bench->require_subcommand(1);
  RegisterBenchIk(*bench);
  RegisterBenchDetect(*bench);
  RegisterBenchTrain(*bench);
  RegisterBenchServe(*bench);
}

}  // namespace graspkit::cli
