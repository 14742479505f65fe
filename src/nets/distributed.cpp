// The launcher's environment → DistributedEnv (distributed.h).
#include "graspkit/nets/distributed.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

extern char** environ;

namespace graspkit::nets {
namespace {

using Env = std::map<std::string, std::string>;

const std::string* Find(const Env& env, const std::string& key) {
  const auto it = env.find(key);
  return it == env.end() || it->second.empty() ? nullptr : &it->second;
}

// A whole-string decimal integer, or nothing.
bool ParseInt(const std::string& s, long& out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtol(s.c_str(), &end, 10);
  return errno == 0 && end && *end == '\0';
}

int IntIn(const Env& env, const std::string& key, long lo, long hi, const std::string& expected) {
  const std::string& s = *Find(env, key);
  long v = 0;
  if (!ParseInt(s, v) || v < lo || v > hi) {
    throw std::invalid_argument(key + ": expected " + expected + ", got \"" + s + "\"");
  }
  return static_cast<int>(v);
}

const std::string& Required(const Env& env, const std::string& key, const std::string& because) {
  const std::string* v = Find(env, key);
  if (!v) throw std::invalid_argument(key + " is not set (" + because + ")");
  return *v;
}

}  // namespace

std::string FirstSlurmHost(const std::string& nodelist) {
  // The first host ends at the first comma outside brackets; each bracket group in it
  // ("[01-04]", "[1,3-5]") is replaced by its first number, zero padding kept.
  std::string host;
  int depth = 0;
  for (size_t i = 0; i < nodelist.size(); ++i) {
    const char c = nodelist[i];
    if (c == '[') {
      if (depth++ > 0) break;
      size_t j = i + 1;
      while (j < nodelist.size() && nodelist[j] != '-' && nodelist[j] != ',' && nodelist[j] != ']') host += nodelist[j++];
      i = j - 1;
      continue;
    }
    if (depth > 0) {
      if (c == ']') --depth;
      continue;
    }
    if (c == ']') {
      depth = -1;
      break;
    }
    if (c == ',') break;
    host += c;
  }
  // Unbalanced: a group left open in the first host, or a ']' without '['.
  size_t open = 0, close = 0;
  for (char c : nodelist) {
    open += c == '[';
    close += c == ']';
  }
  if (host.empty() || depth != 0 || open != close) {
    throw std::invalid_argument("SLURM_JOB_NODELIST: expected a host list such as node[01-04] or a,b, got \"" +
                                nodelist + "\"");
  }
  return host;
}

DistributedEnv DistributedEnvFromMap(const Env& env) {
  DistributedEnv d;
  const long kMaxRanks = 1 << 20;
  std::string rank_key, local_key;
  if (Find(env, "WORLD_SIZE")) {
    d.launcher = "torchrun";
    d.world_size = IntIn(env, "WORLD_SIZE", 1, kMaxRanks, "an integer ≥ 1");
    rank_key = "RANK";
    local_key = "LOCAL_RANK";
  } else if (Find(env, "SLURM_NTASKS")) {
    d.launcher = "slurm";
    d.world_size = IntIn(env, "SLURM_NTASKS", 1, kMaxRanks, "an integer ≥ 1");
    rank_key = "SLURM_PROCID";
    local_key = "SLURM_LOCALID";
  } else {
    return d;  // one process: nothing else is read
  }
  const std::string world = rank_key == "RANK" ? "WORLD_SIZE" : "SLURM_NTASKS";
  const std::string because = world + "=" + std::to_string(d.world_size) + " is";
  Required(env, rank_key, because);
  d.rank = IntIn(env, rank_key, 0, d.world_size - 1,
                 "0.." + std::to_string(d.world_size - 1) + " (" + world + "=" + std::to_string(d.world_size) + ")");
  d.local_rank = Find(env, local_key) ? IntIn(env, local_key, 0, kMaxRanks, "an integer ≥ 0") : 0;
  if (Find(env, "MASTER_PORT")) d.master_port = IntIn(env, "MASTER_PORT", 1, 65535, "a port 1..65535");
  if (const std::string* t = Find(env, "GRASPKIT_DIST_TIMEOUT_S")) {
    char* end = nullptr;
    const double v = std::strtod(t->c_str(), &end);
    if (!end || *end != '\0' || !std::isfinite(v) || v <= 0 || v > 3600) {
      throw std::invalid_argument("GRASPKIT_DIST_TIMEOUT_S: expected seconds in (0, 3600], got \"" + *t + "\"");
    }
    d.timeout_s = v;
  }
  if (const std::string* a = Find(env, "TORCHELASTIC_USE_AGENT_STORE")) d.use_agent_store = *a == "True" || *a == "1";
  if (const std::string* r = Find(env, "TORCHELASTIC_RESTART_COUNT")) d.run_tag = *r;
  if (const std::string* addr = Find(env, "MASTER_ADDR")) {
    d.master_addr = *addr;
  } else if (d.world_size > 1) {
    if (d.launcher == "slurm" && Find(env, "SLURM_JOB_NODELIST")) {
      d.master_addr = FirstSlurmHost(*Find(env, "SLURM_JOB_NODELIST"));
    } else {
      throw std::invalid_argument("MASTER_ADDR is not set (" + because +
                                  (d.launcher == "slurm" ? ", and SLURM_JOB_NODELIST is not" : "") + ")");
    }
  }
  if (d.launcher == "slurm" && Find(env, "SLURM_JOB_ID")) d.run_tag = "slurm" + *Find(env, "SLURM_JOB_ID");
  return d;
}

DistributedEnv DistributedEnvFromProcess() {
  Env env;
  for (char** e = environ; e && *e; ++e) {
    const std::string kv = *e;
    const size_t eq = kv.find('=');
    if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  return DistributedEnvFromMap(env);
}

MicroBatchSlice MicroBatchOf(int batch, int micro_batches, int micro) {
  const int size = batch / micro_batches;
  return {micro * size, (micro + 1) * size};
}

}  // namespace graspkit::nets
