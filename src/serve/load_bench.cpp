#include "graspkit/serve/load_bench.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/stats.h"
#include "graspkit/core/text.h"
#include "graspkit/serve/grasp_client.h"

namespace graspkit::serve {
namespace {

using Clock = std::chrono::steady_clock;

namespace fs = std::filesystem;

// The last non-empty line of a log, for an error message.
std::string LastLine(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// Exit status, or 128 + the signal.
int ExitCode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

std::string FormatDouble(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

}  // namespace

double ProcessRssMb(int pid) {
  std::ifstream in(pid > 0 ? "/proc/" + std::to_string(pid) + "/status" : std::string("/proc/self/status"));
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

ServerProcess::ServerProcess(Params params) : params_(std::move(params)) {
  GRASPKIT_CHECK_ARG(!params_.executable.empty(), "the server's executable is empty");
  GRASPKIT_CHECK_ARG(std::isfinite(params_.start_timeout_s) && params_.start_timeout_s > 0,
                     "start_timeout_s must be > 0, got ", params_.start_timeout_s);
  GRASPKIT_CHECK_DATA(::access(params_.executable.c_str(), X_OK) == 0, params_.executable, ": not an executable");
  if (params_.log_file.empty()) {
    params_.log_file = (fs::temp_directory_path() / ("graspkit-serve-" + std::to_string(::getpid()) + "-" +
                                                    std::to_string(reinterpret_cast<std::uintptr_t>(this)) + ".log"))
                           .string();
    temporary_log_ = true;
  }
  // A constructor that throws runs no destructor: the child and the temporary log go here.
  try {
    Start();
  } catch (...) {
    Release();
    throw;
  }
}

void ServerProcess::Start() {
  std::vector<std::string> args{params_.executable, "serve", "--listen", "127.0.0.1:0"};
  args.insert(args.end(), params_.args.begin(), params_.args.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&files, 2, params_.log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int err = posix_spawn(&pid, params_.executable.c_str(), &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  GRASPKIT_CHECK_DATA(err == 0, params_.executable, ": cannot start it (", std::strerror(err), ")");
  pid_ = pid;
  // Its start-up line names the port it picked ("listening on 127.0.0.1:0, port 40123").
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(params_.start_timeout_s);
  const std::regex port_line("listening on .*, port ([0-9]+)");
  std::smatch m;
  for (;;) {
    const std::string log = ReadFileToString(params_.log_file);  // opened by the spawn
    if (std::regex_search(log, m, port_line)) break;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exit_status_ = ExitCode(status);
      pid_ = -1;
      throw DataError(params_.executable + " serve exited with status " + std::to_string(exit_status_) +
                      " before it listened: " + LastLine(log));
    }
    if (std::chrono::steady_clock::now() > deadline) {
      throw DataError(params_.executable + " serve did not listen within " + FormatDouble(params_.start_timeout_s) +
                      " s: " + LastLine(log));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  address_ = "127.0.0.1:" + m[1].str();
  ClientParams cp;
  cp.address = address_;
  cp.timeout_s = std::max(1.0, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
  model_ = GraspClient(cp).ModelInfo().model();
}

void ServerProcess::Release() {
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  if (temporary_log_) {
    std::error_code ec;
    fs::remove(params_.log_file, ec);
  }
}

ServerProcess::~ServerProcess() { Release(); }

int ServerProcess::Stop(double grace_s) {
  if (pid_ <= 0) return exit_status_;
  ::kill(pid_, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  int status = 0;
  for (;;) {
    if (::waitpid(pid_, &status, WNOHANG) == pid_) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  pid_ = -1;
  exit_status_ = ExitCode(status);
  return exit_status_;
}

std::string GraspkitBeside() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  GRASPKIT_CHECK_DATA(!ec, "cannot read /proc/self/exe: ", ec.message());
  const fs::path here = self.parent_path() / "graspkit", build = self.parent_path().parent_path() / "graspkit" / "graspkit";
  for (const fs::path& p : {here, build}) {
    if (fs::is_regular_file(p) && ::access(p.c_str(), X_OK) == 0) return p.string();
  }
  throw DataError("no graspkit program beside " + self.string() + " (looked for " + here.string() + " and " +
                  build.string() + ")");
}

void LoadBenchParams::Validate() const {
  GRASPKIT_CHECK_ARG(clients >= 1 && clients <= 1024, "clients must be in [1, 1024], got ", clients);
  GRASPKIT_CHECK_ARG(requests >= 1, "requests must be >= 1, got ", requests);
  GRASPKIT_CHECK_ARG(warmup >= 0, "warmup must be >= 0, got ", warmup);
  GRASPKIT_CHECK_ARG(timeout_s > 0, "timeout_s must be > 0, got ", timeout_s);
  GRASPKIT_CHECK_ARG(address.empty() || server_executable.empty(),
                     "an external server (address ", address, ") and a child process (", server_executable,
                     ") exclude each other");
  GRASPKIT_CHECK_ARG(server_pid >= 0, "server_pid must be >= 0, got ", server_pid);
  GRASPKIT_CHECK_ARG(server_pid == 0 || !address.empty(), "server_pid ", server_pid, " needs an external address");
  if (!server_executable.empty()) {
    GRASPKIT_CHECK_ARG(!server.make_detector && server.tls_cert_pem.empty() && server.token.empty(),
                       "a child server takes the model, workers, threads, queue and message size only "
                       "(no detector double, TLS or token)");
  }
}

namespace {

// The load itself, against a running server: the same client threads warm up and then measure
// (threads started for the measurement alone would bring malloc arenas of their own, which an
// in-process RSS would count as growth). `rss` reads the server's memory.
void RunLoad(const LoadBenchParams& params, const std::string& address, const std::function<double()>& rss,
             LoadBenchResult* r) {
  ClientParams cp;
  cp.address = address;
  cp.token = params.server.token;
  cp.timeout_s = params.timeout_s;
  GraspClient client(cp);
  r->clients = params.clients;
  r->requests = params.requests;
  r->rss_start_mb = rss();
  std::mutex m;
  std::condition_variable turn;
  std::vector<double> latencies;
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
    ++r->by_status[status];
    if (status == "OK") latencies.push_back(ms);
  };
  std::vector<std::thread> threads;
  for (int c = 0; c < params.clients; ++c) {
    threads.emplace_back([&] {
      while (next.fetch_add(1) < warmup) call(false);
      {
        std::unique_lock<std::mutex> lock(m);
        if (++warmed == params.clients) {  // the last one in measures the RSS and starts the clock
          r->rss_before_mb = rss();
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
  r->wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  r->rss_after_mb = rss();
  r->throughput_rps = latencies.size() / r->wall_s;
  if (!latencies.empty()) {
    r->p50_ms = Percentile(latencies, 0.5);
    r->p95_ms = Percentile(latencies, 0.95);
    r->p99_ms = Percentile(latencies, 0.99);
    r->max_ms = Percentile(latencies, 1.0);
  }
}

// serve's flags for the fields of ServerParams that a child takes.
std::vector<std::string> ServeFlags(const ServerParams& sp) {
  std::vector<std::string> a{"--workers", std::to_string(sp.workers), "--max-queue", std::to_string(sp.max_queue),
                             "--max-message-mb", FormatDouble(static_cast<double>(sp.max_message_bytes) / (1 << 20))};
  if (!sp.model.empty()) a.insert(a.end(), {"--model", sp.model.string()});
  if (sp.threads > 0) a.insert(a.end(), {"--threads", std::to_string(sp.threads)});
  return a;
}

}  // namespace

LoadBenchResult RunLoadBench(const LoadBenchParams& params) {
  params.Validate();
  LoadBenchResult r;
  r.workers = params.server.workers;
  r.max_queue = params.server.max_queue;
  if (!params.address.empty()) {
    r.server = "external " + params.address;
    ClientParams cp;
    cp.address = params.address;
    cp.token = params.server.token;
    cp.timeout_s = params.timeout_s;
    const v1::ModelInfoResponse info = GraspClient(cp).ModelInfo();
    r.model = info.model().file();
    r.workers = static_cast<int>(info.workers());
    r.max_queue = static_cast<int>(info.max_queue());
    const int pid = params.server_pid;
    RunLoad(params, params.address, [pid] { return pid > 0 ? ProcessRssMb(pid) : 0.0; }, &r);
    return r;
  }
  if (!params.server_executable.empty()) {
    ServerProcess::Params pp;
    pp.executable = params.server_executable;
    pp.args = ServeFlags(params.server);
    pp.log_file = params.server_log;
    ServerProcess child(pp);
    r.server = "child process " + std::to_string(child.pid());
    r.model = child.model().file();
    const int pid = child.pid();
    RunLoad(params, child.address(), [pid] { return ProcessRssMb(pid); }, &r);
    r.server_exit = child.Stop();
    return r;
  }
  ServerParams sp = params.server;
  sp.listen = "127.0.0.1:0";
  GraspServer server(sp);
  r.server = "in process";
  r.model = server.model().file();
  RunLoad(params, "127.0.0.1:" + std::to_string(server.port()), [] { return ProcessRssMb(0); }, &r);
  server.Shutdown();
  return r;
}

nlohmann::json LoadBenchJson(const LoadBenchResult& r) {
  return {{"server", r.server},       {"server_exit", r.server_exit},     {"rss_start_mb", r.rss_start_mb},
          {"clients", r.clients},     {"requests", r.requests},           {"workers", r.workers},
          {"max_queue", r.max_queue}, {"wall_s", r.wall_s},               {"throughput_rps", r.throughput_rps},
          {"p50_ms", r.p50_ms},       {"p95_ms", r.p95_ms},               {"p99_ms", r.p99_ms},
          {"max_ms", r.max_ms},       {"by_status", r.by_status},         {"rss_before_mb", r.rss_before_mb},
          {"rss_after_mb", r.rss_after_mb}, {"model", r.model}};
}

std::string FormatLoadBenchReport(const LoadBenchResult& r) {
  std::string s;
  Appendf(&s, "%d request(s) from %d client(s) to %d worker(s) (queue %d), model %s, server %s\n", r.requests, r.clients,
          r.workers, r.max_queue, r.model.c_str(), r.server.c_str());
  Appendf(&s, "throughput %.2f/s over %.1f s; latency p50 %.1f ms, p95 %.1f ms, p99 %.1f ms, max %.1f ms\n",
          r.throughput_rps, r.wall_s, r.p50_ms, r.p95_ms, r.p99_ms, r.max_ms);
  Appendf(&s, "answers:");
  for (const auto& [status, n] : r.by_status) Appendf(&s, " %s %d", status.c_str(), n);
  Appendf(&s, "\nRSS %.1f MiB at the start, %.1f MiB after the warm-up, %.1f MiB at the end (%+.1f %%)\n", r.rss_start_mb,
          r.rss_before_mb, r.rss_after_mb,
          r.rss_before_mb > 0 ? 100.0 * (r.rss_after_mb - r.rss_before_mb) / r.rss_before_mb : 0.0);
  if (r.server_exit >= 0) Appendf(&s, "the server exited with status %d after SIGTERM\n", r.server_exit);
  return s;
}

}  // namespace graspkit::serve
