// c10d rendezvous, start-up agreement and collectives for data-parallel training (data_parallel.h).
#include "nets/data_parallel.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "graspkit/core/checksum.h"

#ifdef GRASPKIT_HAS_GLOO
#include <c10/util/Exception.h>
#include <c10/util/Logging.h>
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#endif
#ifdef GRASPKIT_HAS_NCCL
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

namespace graspkit::nets {

std::uint64_t TrainingDataHash(const std::vector<LabeledImage>& images) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](std::uint64_t v) { h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2); };
  for (const LabeledImage& im : images) {
    mix(Crc32(im.name.data(), im.name.size()));
    mix(static_cast<std::uint64_t>(im.id));
    mix(static_cast<std::uint64_t>(im.bgr.rows) << 32 | static_cast<std::uint32_t>(im.bgr.cols));
    std::uint32_t crc = 0;
    for (int r = 0; r < im.bgr.rows; ++r) crc = Crc32(im.bgr.ptr(r), im.bgr.cols * im.bgr.elemSize(), crc);
    mix(crc);
    for (const Grasp& g : im.grasps) {
      const double v[5] = {g.x, g.y, g.w, g.h, g.theta};
      mix(Crc32(v, sizeof v));
    }
    mix(im.object_labels.empty() ? 0 : 1);
  }
  return h;
}

#ifndef GRASPKIT_HAS_GLOO

struct DataParallel::Impl {};
DataParallel::DataParallel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DataParallel::~DataParallel() = default;
int DataParallel::rank() const { return 0; }
int DataParallel::world_size() const { return 1; }
bool DataParallel::HasNccl() { return false; }
std::unique_ptr<DataParallel> DataParallel::Connect(const DistributedEnv& env, const Agreement&, const torch::Device&) {
  throw std::runtime_error("rank " + std::to_string(env.rank) + " of " + std::to_string(env.world_size) +
                           ": this graspkit was built without LibTorch's c10d Gloo headers (libgloo-dev), so it "
                           "trains one process only; unset WORLD_SIZE or rebuild with them");
}
void DataParallel::AllReduceSum(const std::vector<torch::Tensor>&) {}
void DataParallel::Broadcast(const std::vector<torch::Tensor>&) {}
void DataParallel::Barrier() {}

#else

namespace {

using Ms = std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

// The first line of an exception's text, without c10's backtrace.
std::string Cause(const std::exception& e) {
  std::string s = e.what();
  if (const auto* c = dynamic_cast<const c10::Error*>(&e)) s = c->what_without_backtrace();
  const size_t nl = s.find('\n');
  if (nl != std::string::npos) s.resize(nl);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

std::string Seconds(double s) {
  std::ostringstream os;
  os << s << " s";
  return os.str();
}

std::vector<uint8_t> Bytes(const std::string& s) { return {s.begin(), s.end()}; }
std::string Text(const std::vector<uint8_t>& b) { return {b.begin(), b.end()}; }

bool IsLoopback(const std::string& host) {
  return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1";
}

// The first key where two JSON values differ, "key: a vs b".
std::string FirstDifference(const nlohmann::json& a, const nlohmann::json& b, const std::string& path) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      const std::string p = path.empty() ? k : path + "." + k;
      if (!b.contains(k)) return p + ": " + v.dump() + " vs absent";
      const std::string d = FirstDifference(v, b.at(k), p);
      if (!d.empty()) return d;
    }
    for (const auto& [k, v] : b.items()) {
      if (!a.contains(k)) return (path.empty() ? k : path + "." + k) + ": absent vs " + v.dump();
    }
    return "";
  }
  return a == b ? "" : path + ": " + a.dump() + " vs " + b.dump();
}

// Groups tensors by dtype, flattened into buckets of at most kBucketBytes, and runs `op` on each.
constexpr std::int64_t kBucketBytes = 16 << 20;

struct Bucket {
  std::vector<torch::Tensor> members;
  torch::Tensor flat;
};

// The buckets live on `device` (NCCL reduces CUDA tensors only; a CPU tensor goes there and back).
std::vector<Bucket> Buckets(const std::vector<torch::Tensor>& tensors, const torch::Device& device) {
  std::map<int, std::vector<Bucket>> by_type;
  std::map<int, std::int64_t> bytes;
  for (const torch::Tensor& t : tensors) {
    if (!t.defined() || t.numel() == 0) continue;
    const int type = static_cast<int>(t.scalar_type());
    std::vector<Bucket>& list = by_type[type];
    const std::int64_t b = t.numel() * static_cast<std::int64_t>(t.element_size());
    if (list.empty() || bytes[type] + b > kBucketBytes) {
      list.emplace_back();
      bytes[type] = 0;
    }
    list.back().members.push_back(t);
    bytes[type] += b;
  }
  std::vector<Bucket> out;
  for (auto& [type, list] : by_type) {
    for (Bucket& bucket : list) {
      std::vector<torch::Tensor> flat;
      for (const torch::Tensor& t : bucket.members) flat.push_back(t.detach().reshape(-1).to(device));
      bucket.flat = torch::cat(flat).contiguous();
      out.push_back(std::move(bucket));
    }
  }
  return out;
}

void Unflatten(const Bucket& bucket) {
  torch::NoGradGuard no_grad;
  std::int64_t offset = 0;
  for (const torch::Tensor& t : bucket.members) {
    const std::int64_t n = t.numel();
    torch::Tensor dst = t;
    dst.copy_(bucket.flat.narrow(0, offset, n).view(t.sizes()));
    offset += n;
  }
}

}  // namespace

struct DataParallel::Impl {
  DistributedEnv env;
  std::string prefix;  // this run's keys in the store
  c10::intrusive_ptr<c10d::TCPStore> store;
  torch::Device device = torch::kCPU;  // where the buckets are reduced
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;  // CPU tensors
#ifdef GRASPKIT_HAS_NCCL
  c10::intrusive_ptr<c10d::ProcessGroupNCCL> nccl;  // CUDA tensors (set instead of pg)
#endif

  // One collective on whichever backend this run uses.
  template <class Op>
  c10::intrusive_ptr<c10d::Work> Run(Op op) {
#ifdef GRASPKIT_HAS_NCCL
    if (nccl) return op(*nccl);
#endif
    return op(*pg);
  }

  std::string Who() const {
    return "rank " + std::to_string(env.rank) + " of " + std::to_string(env.world_size);
  }

  // After a failed collective: every survivor checks in at the store; ranks that do not within a
  // few seconds are the lost ones. A store that cannot be reached means its host, rank 0, is lost.
  std::string LostRanks() {
    const std::string alive = prefix + "alive/";
    try {
      store->set(alive + std::to_string(env.rank), Bytes("1"));
    } catch (const std::exception&) {
      return env.use_agent_store ? "the rendezvous store (torchrun's agent)" : "rank 0";
    }
    std::vector<int> missing;
    for (int r = 0; r < env.world_size; ++r) {
      if (r != env.rank) missing.push_back(r);
    }
    const auto deadline = Clock::now() + Ms(static_cast<std::int64_t>(1000 * std::min(5.0, env.timeout_s)));
    try {
      while (!missing.empty() && Clock::now() < deadline) {
        std::vector<int> still;
        for (int r : missing) {
          if (!store->check({alive + std::to_string(r)})) still.push_back(r);
        }
        missing.swap(still);
        if (!missing.empty()) std::this_thread::sleep_for(Ms(100));
      }
    } catch (const std::exception&) {
      return env.use_agent_store ? "the rendezvous store (torchrun's agent)" : "rank 0";
    }
    // Rank 0 hosts the store: it stays a little longer so that the others finish their check.
    if (env.rank == 0 && !env.use_agent_store) std::this_thread::sleep_for(Ms(1500));
    std::string list;
    for (int r : missing) list += (list.empty() ? "rank " : ", rank ") + std::to_string(r);
    return list;
  }

  [[noreturn]] void Lost(const char* op, const std::exception& e) {
    const std::string cause = Cause(e);
    const std::string lost = LostRanks();
    if (lost.empty()) {
      throw std::runtime_error("data-parallel training failed on " + Who() + " in " + op + ": " + cause);
    }
    throw std::runtime_error("data-parallel training stopped on " + Who() + ": lost " + lost + " (" + op +
                             ": " + cause + ")");
  }

  void Wait(const char* op, const std::vector<c10::intrusive_ptr<c10d::Work>>& works) {
    try {
      for (const auto& w : works) w->wait();
    } catch (const std::exception& e) {
      Lost(op, e);
    }
  }
};

DataParallel::DataParallel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DataParallel::~DataParallel() = default;
int DataParallel::rank() const { return impl_->env.rank; }
int DataParallel::world_size() const { return impl_->env.world_size; }

bool DataParallel::HasNccl() {
#ifdef GRASPKIT_HAS_NCCL
  return true;
#else
  return false;
#endif
}

std::unique_ptr<DataParallel> DataParallel::Connect(const DistributedEnv& env, const Agreement& agreement,
                                                    const torch::Device& device) {
  // A peer that vanishes leaves sockets that raise SIGPIPE on write; the write's error is what
  // names the lost rank, so the signal must not end this process first.
  std::signal(SIGPIPE, SIG_IGN);
  // c10d logs connection retries and failures on stderr (glog); the failure is our one line,
  // with c10d's message as its cause.
  FLAGS_caffe2_log_level = std::max<int>(FLAGS_caffe2_log_level, 3);
#ifdef C10_USE_GLOG
  FLAGS_minloglevel = std::max<int>(FLAGS_minloglevel, 3);
#endif

  auto impl = std::make_unique<Impl>();
  impl->env = env;
  impl->device = device;
  impl->prefix = "graspkit/" + env.run_tag + "/";
  const Ms timeout(static_cast<std::int64_t>(1000 * env.timeout_s));
  const std::string who = impl->Who();
  const std::string master = env.master_addr + ":" + std::to_string(env.master_port);
  const bool host = env.rank == 0 && !env.use_agent_store;

  c10d::TCPStoreOptions o;
  o.port = static_cast<std::uint16_t>(env.master_port);
  o.isServer = host;
  o.numWorkers = static_cast<std::size_t>(env.world_size);
  o.waitWorkers = false;  // joined below, so that a bind or connect failure reads apart from a missing rank
  o.timeout = timeout;
  try {
    impl->store = c10::make_intrusive<c10d::TCPStore>(env.master_addr, o);
  } catch (const std::exception& e) {
    if (host) {
      throw std::runtime_error(who + ": cannot host the rendezvous on MASTER_PORT " + std::to_string(env.master_port) +
                               " (" + Cause(e) + "); is the port in use?");
    }
    throw std::runtime_error(who + ": cannot reach the rendezvous at MASTER_ADDR:MASTER_PORT " + master + " within " +
                             Seconds(env.timeout_s) + " (" + Cause(e) + ")");
  }
  const std::string p = impl->prefix;
  std::vector<std::string> joined;
  try {
    impl->store->set(p + "options/" + std::to_string(env.rank), Bytes(agreement.options_json));
    impl->store->set(p + "data/" + std::to_string(env.rank),
                     Bytes(std::to_string(agreement.data_hash) + " " + std::to_string(agreement.data_images)));
    for (int r = 0; r < env.world_size; ++r) joined.push_back(p + "data/" + std::to_string(r));
    impl->store->wait(joined, timeout);
  } catch (const std::exception& e) {
    int present = 0;
    try {
      for (const std::string& k : joined) present += impl->store->check({k}) ? 1 : 0;
    } catch (const std::exception&) {
    }
    throw std::runtime_error(who + ": only " + std::to_string(present) + " of " + std::to_string(env.world_size) +
                             " ranks joined the rendezvous at " + master + " within " + Seconds(env.timeout_s) +
                             " (" + Cause(e) + ")");
  }
  // Every rank compares every rank with rank 0, so that all report the same difference; none
  // leaves before all have read (rank 0's leaving would take the store with it).
  std::string mismatch;
  try {
    const nlohmann::json options0 = nlohmann::json::parse(Text(impl->store->get(p + "options/0")));
    const std::string data0 = Text(impl->store->get(p + "data/0"));
    for (int r = 1; r < env.world_size && mismatch.empty(); ++r) {
      const std::string rs = std::to_string(r);
      const nlohmann::json other = nlohmann::json::parse(Text(impl->store->get(p + "options/" + rs)));
      const std::string d = FirstDifference(options0, other, "");
      if (!d.empty()) {
        mismatch = "rank " + rs + " was started with other training options than rank 0 (" + d + ", rank 0 vs rank " +
                   rs + ")";
        break;
      }
      const std::string data = Text(impl->store->get(p + "data/" + rs));
      if (data != data0) {
        auto split = [](const std::string& s) {
          const size_t sp = s.find(' ');
          return std::make_pair(s.substr(0, sp), s.substr(sp + 1));
        };
        const auto [h0, n0] = split(data0);
        const auto [hr, nr] = split(data);
        mismatch = "rank " + rs + " was started on other data than rank 0 (" + nr + " images, fingerprint " + hr +
                   " vs " + n0 + " images, fingerprint " + h0 + ")";
      }
    }
    impl->store->add(p + "checked", 1);
  } catch (const std::exception& e) {
    throw std::runtime_error(who + ": the rendezvous at " + master + " failed while the ranks compared their options (" +
                             Cause(e) + ")");
  }
  // Wait until every rank has read; a store gone meanwhile means its host saw the count complete
  // and left (after a pause that lets the last readers see it too), or died: the process group
  // below then says so.
  try {
    const auto deadline = Clock::now() + timeout;
    while (impl->store->add(p + "checked", 0) < env.world_size && Clock::now() < deadline) {
      std::this_thread::sleep_for(Ms(20));
    }
    if (host) std::this_thread::sleep_for(Ms(300));
  } catch (const std::exception&) {
  }
  if (!mismatch.empty()) throw std::runtime_error(who + ": " + mismatch);

#ifdef GRASPKIT_HAS_NCCL
  if (device.is_cuda()) {
    try {
      auto options = c10d::ProcessGroupNCCL::Options::create();
      options->timeout = timeout;
      auto pg_store = c10::make_intrusive<c10d::PrefixStore>(p + "pg", impl->store);
      impl->nccl = c10::make_intrusive<c10d::ProcessGroupNCCL>(pg_store, env.rank, env.world_size, options);
    } catch (const std::exception& e) {
      throw std::runtime_error(who + ": cannot connect the NCCL process group within " + Seconds(env.timeout_s) +
                               " (" + Cause(e) + ")");
    }
    return std::unique_ptr<DataParallel>(new DataParallel(std::move(impl)));
  }
#endif
  auto options = c10d::ProcessGroupGloo::Options::create(timeout);
  try {
    options->devices.push_back(IsLoopback(env.master_addr)
                                   ? c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1")
                                   : c10d::ProcessGroupGloo::createDefaultDevice());
    auto pg_store = c10::make_intrusive<c10d::PrefixStore>(p + "pg", impl->store);
    impl->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(pg_store, env.rank, env.world_size, options);
  } catch (const std::exception& e) {
    throw std::runtime_error(who + ": cannot connect the Gloo process group within " + Seconds(env.timeout_s) + " (" +
                             Cause(e) + ")");
  }
  return std::unique_ptr<DataParallel>(new DataParallel(std::move(impl)));
}

void DataParallel::AllReduceSum(const std::vector<torch::Tensor>& tensors) {
  std::vector<Bucket> buckets = Buckets(tensors, impl_->device);
  std::vector<c10::intrusive_ptr<c10d::Work>> works;
  try {
    for (Bucket& b : buckets) {
      std::vector<at::Tensor> one{b.flat};
      works.push_back(impl_->Run([&](auto& pg) { return pg.allreduce(one); }));
    }
  } catch (const std::exception& e) {
    impl_->Lost("all-reduce", e);
  }
  impl_->Wait("all-reduce", works);
  for (const Bucket& b : buckets) Unflatten(b);
}

void DataParallel::Broadcast(const std::vector<torch::Tensor>& tensors) {
  std::vector<Bucket> buckets = Buckets(tensors, impl_->device);
  std::vector<c10::intrusive_ptr<c10d::Work>> works;
  try {
    for (Bucket& b : buckets) {
      std::vector<at::Tensor> one{b.flat};
      works.push_back(impl_->Run([&](auto& pg) { return pg.broadcast(one); }));
    }
  } catch (const std::exception& e) {
    impl_->Lost("broadcast", e);
  }
  impl_->Wait("broadcast", works);
  for (const Bucket& b : buckets) Unflatten(b);
}

void DataParallel::Barrier() {
  std::vector<c10::intrusive_ptr<c10d::Work>> works;
  try {
    works.push_back(impl_->Run([](auto& pg) { return pg.barrier(); }));
  } catch (const std::exception& e) {
    impl_->Lost("barrier", e);
  }
  impl_->Wait("barrier", works);
}

#endif  // GRASPKIT_HAS_GLOO

}  // namespace graspkit::nets
