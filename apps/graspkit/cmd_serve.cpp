// graspkit serve: the pipeline as a gRPC service (graspkit/serve, proto/graspkit/v1) until SIGTERM
// or Ctrl-C. Its client command, detect-remote, is cmd_detect_remote.cpp.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "graspkit/core/file_io.h"
#include "graspkit/nets/model_lookup.h"
#include "graspkit/serve/grasp_server.h"

namespace graspkit::cli {

void RegisterDetectRemote(CLI::App& app);  // cmd_detect_remote.cpp

namespace {
void Log(const std::string& text) { std::fprintf(stderr, "%s\n", serve::ServeLogLine(text).c_str()); }
}  // namespace

void RegisterServe(CLI::App& app) {
  auto* cmd = app.add_subcommand("serve", "Serve detection over gRPC (graspkit.v1.GraspService) until SIGTERM or Ctrl-C");
  struct Opts {
    serve::ServerParams p;  // --listen, --workers, --threads, --max-queue
    std::string model, token_file, cert, key;
    double max_message_mb = 64;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--listen", o->p.listen, "host:port (default 127.0.0.1:50051, loopback; port 0: any free one)");
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped model)");
  cmd->add_option("--workers", o->p.workers, "Detectors, each on its own thread (default 1)")->check(IntRange(1, 64));
  cmd->add_option("--threads", o->p.threads, "LibTorch threads per call (default: the cores over the workers)")
      ->check(IntRange(0, 256));
  cmd->add_option("--max-queue", o->p.max_queue, "Calls that may wait for a worker; more: RESOURCE_EXHAUSTED (default 16)")
      ->check(IntRange(1, 100000));
  cmd->add_option("--token-file", o->token_file, "Require authorization: Bearer <the file's token> on every call");
  auto* cert = cmd->add_option("--tls-cert", o->cert, "TLS certificate chain, PEM");
  auto* key = cmd->add_option("--tls-key", o->key, "TLS private key, PEM");
  cert->needs(key);
  key->needs(cert);
  cmd->add_option("--max-message-mb", o->max_message_mb, "Largest request, MiB; larger: RESOURCE_EXHAUSTED (default 64)")
      ->check(FiniteRange(0.01, 2000));
  cmd->callback([o] {
    // SIGTERM and SIGINT are taken by sigwait below: blocked before any thread starts, so every
    // thread inherits the mask.
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGTERM);
    sigaddset(&stop, SIGINT);
    pthread_sigmask(SIG_BLOCK, &stop, nullptr);
    serve::ServerParams& p = o->p;
    p.max_message_bytes = static_cast<std::int64_t>(o->max_message_mb * (1 << 20));
    if (!o->token_file.empty()) p.token = serve::TokenFromFileText(ReadFileToString(o->token_file), "--token-file " + o->token_file);
    if (!o->cert.empty()) {
      p.tls_cert_pem = ReadFileToString(o->cert);
      p.tls_key_pem = ReadFileToString(o->key);
    }
    p.model = nets::ResolveModelPath(o->model);
    p.on_request = [](const serve::RequestLog& l) { Log(serve::FormatRequestLog(l)); };
    serve::SilenceGrpcLogs();
    serve::GraspServer server(p);
    Log(serve::DescribeListening(p, server));
    int sig = 0;
    sigwait(&stop, &sig);
    Log(std::string(sig == SIGTERM ? "SIGTERM" : "SIGINT") + ": stopping, calls in flight finish");
    server.Shutdown();
    Log("stopped");
  });
  RegisterDetectRemote(app);
}

}  // namespace graspkit::cli
