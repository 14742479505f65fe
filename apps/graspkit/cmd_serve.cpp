// graspkit serve: the pipeline as a gRPC service (graspkit/serve, proto/graspkit/v1) until SIGTERM
// or Ctrl-C. Its client command, detect-remote, is cmd_detect_remote.cpp.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include "commands.h"
#include "graspkit/core/file_io.h"
#include "graspkit/nets/model_lookup.h"
#include "graspkit/serve/grasp_server.h"

namespace graspkit::cli {

void RegisterDetectRemote(CLI::App& app);  // cmd_detect_remote.cpp

namespace {

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

void RegisterServe(CLI::App& app) {
  auto* cmd = app.add_subcommand("serve", "Serve detection over gRPC (graspkit.v1.GraspService) until SIGTERM or Ctrl-C");
  struct Opts {
    std::string listen = "127.0.0.1:50051", model, token_file, cert, key;
    int workers = 1, threads = 0, max_queue = 16;
    double max_message_mb = 64;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--listen", o->listen, "host:port (default 127.0.0.1:50051, loopback; port 0: any free one)");
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped model)");
  cmd->add_option("--workers", o->workers, "Detectors, each on its own thread (default 1)")->check(IntRange(1, 64));
  cmd->add_option("--threads", o->threads, "LibTorch threads per call (default: the cores over the workers)")
      ->check(IntRange(0, 256));
  cmd->add_option("--max-queue", o->max_queue, "Calls that may wait for a worker; more: RESOURCE_EXHAUSTED (default 16)")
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
    serve::ServerParams p;
    p.listen = o->listen;
    p.workers = o->workers;
    p.threads = o->threads;
    p.max_queue = o->max_queue;
    p.max_message_bytes = static_cast<std::int64_t>(o->max_message_mb * (1 << 20));
    if (!o->token_file.empty()) p.token = serve::TokenFromFileText(ReadFileToString(o->token_file), "--token-file " + o->token_file);
    if (!o->cert.empty()) {
      p.tls_cert_pem = ReadFileToString(o->cert);
      p.tls_key_pem = ReadFileToString(o->key);
    }
    p.model = nets::ResolveModelPath(o->model);
    p.on_request = [](const serve::RequestLog& l) {
      std::fprintf(stderr, "I %s graspkit serve: %s\n", UtcNow().c_str(), serve::FormatRequestLog(l).c_str());
    };
    serve::SilenceGrpcLogs();
    serve::GraspServer server(p);
    std::fprintf(stderr, "I %s graspkit serve: listening on %s, port %d (%s, %d worker(s), queue %d, %s, %s)\n",
                 UtcNow().c_str(), o->listen.c_str(), server.port(), server.model().file().c_str(), o->workers,
                 o->max_queue, p.tls_cert_pem.empty() ? "plaintext" : "TLS", p.token.empty() ? "no token" : "token");
    int sig = 0;
    sigwait(&stop, &sig);
    std::fprintf(stderr, "I %s graspkit serve: %s: stopping, calls in flight finish\n", UtcNow().c_str(),
                 sig == SIGTERM ? "SIGTERM" : "SIGINT");
    server.Shutdown();
    std::fprintf(stderr, "I %s graspkit serve: stopped\n", UtcNow().c_str());
  });
  RegisterDetectRemote(app);
}

}  // namespace graspkit::cli
