#pragma once
/// @file
/// `graspkit-lab bench serve`: a server on loopback under C concurrent clients, each sending the
/// same Detect request until N have been sent in all; throughput, latency percentiles, the
/// answers by status, and the server's resident memory after a warm-up and at the end.
///
/// The server runs in one of three places: a GraspServer in the bench's own process (its RSS then
/// counts the clients too, and the clients take CPU from it); `graspkit serve` as a child process
/// (ServerProcess: its own RSS, read from /proc, and a SIGTERM stop that must exit 0); or a server
/// already running at an address.

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/serve/grasp_server.h"

namespace graspkit::serve {

/// VmRSS of /proc/<pid>/status in MiB (pid 0: this process); 0 when it cannot be read.
double ProcessRssMb(int pid = 0);

/// `graspkit serve` in a child process on loopback, for measurements where the server must not
/// share the clients' process. Started on construction, stopped by Stop() (or, killed, by the
/// destructor).
class ServerProcess {
 public:
  struct Params {
    std::string executable;         ///< The graspkit program. @pre an executable file.
    std::vector<std::string> args;  ///< serve's flags after `--listen 127.0.0.1:0`.
    /// The child's stderr (its start-up line, one line per call). Empty: a temporary file,
    /// removed by the destructor.
    std::string log_file;
    double start_timeout_s = 120;   ///< Until its ModelInfo answers. @pre > 0.
  };

  /// Spawns `executable serve --listen 127.0.0.1:0 args...` (stdout to /dev/null, stderr to the
  /// log), reads the port it picked from its start-up line, and waits until ModelInfo answers.
  /// @throws std::invalid_argument for bad params; DataError when it cannot be spawned, exits
  ///   first (with the log's last line) or does not answer in time.
  explicit ServerProcess(Params params);
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int pid() const { return pid_; }
  const std::string& address() const { return address_; }  ///< "127.0.0.1:PORT".
  const v1::ModelIdentity& model() const { return model_; }
  const std::string& log_file() const { return params_.log_file; }
  /// SIGTERM, then waits up to grace_s for the exit (then SIGKILL).
  /// @return its exit status, or 128 + the signal that ended it. Idempotent.
  int Stop(double grace_s = 30);

 private:
  void Start();    // spawns it and waits for it
  void Release();  // kills it if it runs, removes a temporary log
  Params params_;
  bool temporary_log_ = false;
  int pid_ = -1;
  int exit_status_ = -1;
  std::string address_;
  v1::ModelIdentity model_;
};

/// The graspkit program beside the running one: in its folder (an installed bin/), or in
/// ../graspkit/ (the build tree, apps/graspkit-lab beside apps/graspkit).
/// @throws DataError naming both places when neither holds it.
std::string GraspkitBeside();

struct LoadBenchParams {
  /// In process: its `listen` is replaced by 127.0.0.1:0. Child: model, workers, threads,
  /// max_queue and max_message_bytes become serve's flags (make_detector, TLS and token are not
  /// passed: @pre empty). External: ignored.
  ServerParams server;
  /// Not empty: the server is `graspkit serve` from this program as a child process
  /// (ServerProcess), stopped with SIGTERM at the end; RSS is the child's alone.
  std::string server_executable;
  std::string server_log;  ///< The child's stderr (ServerProcess::Params::log_file).
  /// Not empty: a server already running at this host:port (plaintext, `server.token` sent).
  std::string address;
  int server_pid = 0;      ///< External: the process whose RSS is read; 0: none read.
  v1::DetectRequest request;
  int clients = 8;        ///< Concurrent callers. @pre in [1, 1024].
  int requests = 200;     ///< Calls in all, after the warm-up. @pre ≥ 1.
  int warmup = 0;         ///< Calls before the measurement (0: 2 per client).
  double timeout_s = 60;  ///< Each call's deadline. @pre > 0.
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

struct LoadBenchResult {
  std::string server;  ///< "in process", "child process 1234", "external 127.0.0.1:50051".
  int clients = 0, requests = 0, workers = 0, max_queue = 0;
  double wall_s = 0;
  double throughput_rps = 0;           ///< OK answers per second of wall time.
  double p50_ms = 0, p95_ms = 0, p99_ms = 0, max_ms = 0;  ///< Latency of the OK answers.
  std::map<std::string, int> by_status;  ///< "OK", "RESOURCE_EXHAUSTED", ...
  /// The server's VmRSS (in process: the whole process's) before the warm-up, after it, and at
  /// the end, MiB; 0 when not read (an external server without a pid).
  double rss_start_mb = 0, rss_before_mb = 0, rss_after_mb = 0;
  std::string model;
  int server_exit = -1;  ///< Child: its exit status after SIGTERM (0: a clean stop); else -1.
};

/// Starts the server (in process or as a child; an external one is only called), warms it up,
/// runs the load on the same client threads, stops the server.
/// @throws as GraspServer or ServerProcess; std::invalid_argument for bad params.
LoadBenchResult RunLoadBench(const LoadBenchParams& params);

nlohmann::json LoadBenchJson(const LoadBenchResult& result);
std::string FormatLoadBenchReport(const LoadBenchResult& result);

}  // namespace graspkit::serve
