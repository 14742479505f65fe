#include "graspkit/serve/load_bench.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "graspkit/core/error.h"
#include "graspkit/core/stats.h"
#include "graspkit/core/text.h"
#include "graspkit/serve/grasp_client.h"

namespace graspkit::serve {
namespace {

using Clock = std::chrono::steady_clock;

double RssMb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kb = 0;
      in >> kb;
      return kb / 1024.0;
    }
    in.ignore(1 << 20, '\n');
  }
  return 0.0;
}

}  // namespace

void LoadBenchParams::Validate() const {
  GRASPKIT_CHECK_ARG(clients >= 1 && clients <= 1024, "clients must be in [1, 1024], got ", clients);
  GRASPKIT_CHECK_ARG(requests >= 1, "requests must be >= 1, got ", requests);
  GRASPKIT_CHECK_ARG(warmup >= 0, "warmup must be >= 0, got ", warmup);
  GRASPKIT_CHECK_ARG(timeout_s > 0, "timeout_s must be > 0, got ", timeout_s);
}

LoadBenchResult RunLoadBench(const LoadBenchParams& params) {
  params.Validate();
  ServerParams sp = params.server;
  sp.listen = "127.0.0.1:0";
  GraspServer server(sp);
  ClientParams cp;
  cp.address = "127.0.0.1:" + std::to_string(server.port());
  cp.token = sp.token;
  cp.timeout_s = params.timeout_s;
  GraspClient client(cp);
  LoadBenchResult r;
  r.clients = params.clients;
  r.requests = params.requests;
  r.workers = sp.workers;
  r.max_queue = sp.max_queue;
  r.model = server.model().file();
  std::mutex m;
  std::condition_variable turn;
  std::vector<double> latencies;
  // The same client threads warm up and then measure: threads started for the measurement alone
  // would bring malloc arenas of their own, which the RSS would count as growth.
  const int warmup = params.warmup > 0 ? params.warmup : 2 * params.clients;
  std::atomic<int> next{0};
  int warmed = 0;
  bool go = false;
  Clock::time_point start;
  const auto call = [&](bool record) {
    const auto t0 = Clock::now();
    std::string status = "OK";
    try {
      client.Detect(params.request);
    } catch (const ServiceError& e) {
      status = e.code_name();
    }
    if (!record) return;
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(m);
    ++r.by_status[status];
    if (status == "OK") latencies.push_back(ms);
  };
  std::vector<std::thread> threads;
  for (int c = 0; c < params.clients; ++c) {
    threads.emplace_back([&] {
      while (next.fetch_add(1) < warmup) call(false);
      {
        std::unique_lock<std::mutex> lock(m);
        if (++warmed == params.clients) {  // the last one in measures the RSS and starts the clock
          r.rss_before_mb = RssMb();
          next = 0;
          start = Clock::now();
          go = true;
          turn.notify_all();
        }
        turn.wait(lock, [&] { return go; });
      }
      while (next.fetch_add(1) < params.requests) call(true);
    });
  }
  for (std::thread& t : threads) t.join();
  r.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  r.rss_after_mb = RssMb();
  server.Shutdown();
  r.throughput_rps = latencies.size() / r.wall_s;
  if (!latencies.empty()) {
    r.p50_ms = Percentile(latencies, 0.5);
    r.p95_ms = Percentile(latencies, 0.95);
    r.p99_ms = Percentile(latencies, 0.99);
    r.max_ms = Percentile(latencies, 1.0);
  }
  return r;
}

nlohmann::json LoadBenchJson(const LoadBenchResult& r) {
  return {{"clients", r.clients},     {"requests", r.requests},           {"workers", r.workers},
          {"max_queue", r.max_queue}, {"wall_s", r.wall_s},               {"throughput_rps", r.throughput_rps},
          {"p50_ms", r.p50_ms},       {"p95_ms", r.p95_ms},               {"p99_ms", r.p99_ms},
          {"max_ms", r.max_ms},       {"by_status", r.by_status},         {"rss_before_mb", r.rss_before_mb},
          {"rss_after_mb", r.rss_after_mb}, {"model", r.model}};
}

std::string FormatLoadBenchReport(const LoadBenchResult& r) {
  std::string s;
  Appendf(&s, "%d request(s) from %d client(s) to %d worker(s) (queue %d), model %s\n", r.requests, r.clients, r.workers,
          r.max_queue, r.model.c_str());
  Appendf(&s, "throughput %.2f/s over %.1f s; latency p50 %.1f ms, p95 %.1f ms, p99 %.1f ms, max %.1f ms\n",
          r.throughput_rps, r.wall_s, r.p50_ms, r.p95_ms, r.p99_ms, r.max_ms);
  Appendf(&s, "answers:");
  for (const auto& [status, n] : r.by_status) Appendf(&s, " %s %d", status.c_str(), n);
  Appendf(&s, "\nRSS %.1f MiB after the warm-up, %.1f MiB at the end (%+.1f %%)\n", r.rss_before_mb, r.rss_after_mb,
          r.rss_before_mb > 0 ? 100.0 * (r.rss_after_mb - r.rss_before_mb) / r.rss_before_mb : 0.0);
  return s;
}

}  // namespace graspkit::serve
