#pragma once
/// @file
/// `graspkit-lab bench serve`: a GraspServer on loopback under C concurrent clients, each sending
/// the same Detect request until N have been sent in all; throughput, latency percentiles, the
/// answers by status, and the process's resident memory after a warm-up and at the end (server
/// and clients share the process; the clients hold a few requests).

#include <map>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/serve/grasp_server.h"

namespace graspkit::serve {

struct LoadBenchParams {
  ServerParams server;    ///< Its `listen` is replaced by 127.0.0.1:0.
  v1::DetectRequest request;
  int clients = 8;        ///< Concurrent callers. @pre in [1, 1024].
  int requests = 200;     ///< Calls in all, after the warm-up. @pre ≥ 1.
  int warmup = 0;         ///< Calls before the measurement (0: 2 per client).
  double timeout_s = 60;  ///< Each call's deadline. @pre > 0.
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

struct LoadBenchResult {
  int clients = 0, requests = 0, workers = 0, max_queue = 0;
  double wall_s = 0;
  double throughput_rps = 0;           ///< OK answers per second of wall time.
  double p50_ms = 0, p95_ms = 0, p99_ms = 0, max_ms = 0;  ///< Latency of the OK answers.
  std::map<std::string, int> by_status;  ///< "OK", "RESOURCE_EXHAUSTED", ...
  double rss_before_mb = 0, rss_after_mb = 0;  ///< VmRSS after the warm-up and at the end, MiB.
  std::string model;
};

/// Starts the server, warms it up, runs the load, shuts it down.
/// @throws as GraspServer; std::invalid_argument for bad params.
LoadBenchResult RunLoadBench(const LoadBenchParams& params);

nlohmann::json LoadBenchJson(const LoadBenchResult& result);
std::string FormatLoadBenchReport(const LoadBenchResult& result);

}  // namespace graspkit::serve
