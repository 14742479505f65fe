// graspkit-lab bench serve: graspkit serve on loopback under concurrent clients (graspkit/serve/load_bench.h).
#include <memory>
#include <string>

#include "commands.h"
#include "graspkit/data/cornell.h"
#include "graspkit/nets/bench_detect.h"
#include "graspkit/nets/model_lookup.h"
#include "graspkit/serve/load_bench.h"

namespace graspkit::cli {

void RegisterBenchServe(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("serve", "Load graspkit serve on loopback: throughput, latency percentiles, statuses, RSS");
  struct Opts {
    serve::LoadBenchParams p;
    std::string model, image;
    bool json = false, process = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--clients", o->p.clients, "Concurrent clients (default 8)")->check(IntRange(1, 1024));
  cmd->add_option("--requests", o->p.requests, "Calls in all, after the warm-up (default 200)")->check(IntRange(1, 10000000));
  cmd->add_option("--workers", o->p.server.workers, "Server workers (default 1)")->check(IntRange(1, 64));
  cmd->add_option("--threads", o->p.server.threads, "LibTorch threads (default: the cores over the workers)")->check(IntRange(0, 256));
  cmd->add_option("--max-queue", o->p.server.max_queue, "Server queue (default 16)")->check(IntRange(1, 100000));
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped model)");
  cmd->add_option("--image", o->image, "RGB image (default: bench detect's seeded random 640x480 image)");
  cmd->add_option("--warmup", o->p.warmup, "Calls before the measurement (default 2 per client)")->check(IntRange(0, 10000000));
  cmd->add_option("--timeout-s", o->p.timeout_s, "Each call's deadline (default 60)")->check(Positive());
  cmd->add_flag("--process", o->process, "Run the server as a child process: graspkit serve from beside graspkit-lab");
  cmd->add_option("--graspkit", o->p.server_executable, "--process with this graspkit program")->check(CLI::ExistingFile);
  cmd->add_option("--server-log", o->p.server_log, "--process: the server's stderr to this file");
  cmd->add_option("--server", o->p.address, "Load a running server at host:port instead (loopback)");
  cmd->add_option("--server-pid", o->p.server_pid, "--server: its pid, for its RSS")->check(IntRange(1, 1 << 30));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const cv::Mat image = o->image.empty() ? nets::DefaultBenchImage() : ReadRgbImage(o->image);
    PipelineInput in;
    in.bgr = image;
    o->p.request = serve::MakeDetectRequest(in, {});
    if (o->p.address.empty()) o->p.server.model = nets::ResolveModelPath(o->model);
    if (o->process && o->p.server_executable.empty()) o->p.server_executable = serve::GraspkitBeside();
    serve::SilenceGrpcLogs();
    const serve::LoadBenchResult r = serve::RunLoadBench(o->p);
    PrintReport(o->json, serve::LoadBenchJson(r), serve::FormatLoadBenchReport(r));
  });
}

}  // namespace graspkit::cli
