#pragma once
/// @file
/// Where a data-parallel training process stands among its peers, read from the environment a
/// launcher sets: `torchrun` (RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT) or Slurm's
/// `srun` (SLURM_PROCID, SLURM_NTASKS, SLURM_LOCALID, the master from MASTER_ADDR or the first
/// host of SLURM_JOB_NODELIST). Pure functions of an environment map, so that they are tested
/// without a launcher; TrainDetector (train.h) runs data-parallel when `world_size > 1`.
/// No LibTorch in this header.

#include <map>
#include <string>

namespace graspkit::nets {

/// One process's place in a data-parallel run. The default is the one-process run.
struct DistributedEnv {
  int rank = 0;                  ///< Global rank. @pre 0 ≤ rank < world_size.
  int world_size = 1;            ///< Processes in the run. @pre ≥ 1.
  int local_rank = 0;            ///< Rank on this machine (picks cuda:N). @pre ≥ 0.
  std::string master_addr;       ///< Host of the rendezvous store (rank 0's machine); set when world_size > 1.
  int master_port = 29500;       ///< TCP port of the store. @pre 1..65535.
  /// torchrun with a static rendezvous starts the store in its agent (TORCHELASTIC_USE_AGENT_STORE):
  /// rank 0 then joins it as a client instead of hosting it.
  bool use_agent_store = false;
  /// Seconds to wait for the rendezvous (every rank joined, or the master reached) and for each
  /// collective operation before a peer counts as lost (GRASPKIT_DIST_TIMEOUT_S; default 60).
  /// @pre in (0, 3600].
  double timeout_s = 60.0;
  /// Keys of the run in a store shared by restarts (TORCHELASTIC_RESTART_COUNT), so that a
  /// restarted run does not read its predecessor's keys.
  std::string run_tag = "0";
  std::string launcher;          ///< "torchrun", "slurm" or "" (one process): for messages.

  bool distributed() const { return world_size > 1; }
};

/// Reads the environment map (variable → value). WORLD_SIZE, when set, wins over Slurm's
/// variables; with neither, the one-process default. The checks name the variable and its value:
/// @throws std::invalid_argument for a non-integer or out-of-range value ("WORLD_SIZE: expected an
///   integer ≥ 1, got \"0\"", "RANK: expected 0..1 (WORLD_SIZE=2), got 2"), a missing variable
///   ("RANK is not set (WORLD_SIZE=2 is)"), MASTER_ADDR missing with world_size > 1 (torchrun; for
///   Slurm without SLURM_JOB_NODELIST either), a MASTER_PORT outside 1..65535 or a bad
///   GRASPKIT_DIST_TIMEOUT_S.
DistributedEnv DistributedEnvFromMap(const std::map<std::string, std::string>& env);

/// DistributedEnvFromMap over this process's environment (`environ`).
DistributedEnv DistributedEnvFromProcess();

/// The first host of a Slurm node list: "node[01-04]" → "node01", "a,b" → "a",
/// "rack[2-3]-n[7,9]" → "rack2-n7", "gpu17" → "gpu17".
/// @throws std::invalid_argument for an empty list or unbalanced brackets, naming the list.
std::string FirstSlurmHost(const std::string& nodelist);

/// The images of one step that micro-batch `micro` of `micro_batches` takes: positions
/// [micro · batch / micro_batches, (micro + 1) · batch / micro_batches) of the step's `batch`
/// images. Rank r of W with K accumulation steps runs micro-batches r·K … r·K + K − 1, so that
/// rank r's micro-batch k is the one-process run's accumulation step r·K + k with K·W steps: the
/// ranks' shards of an epoch are disjoint, and together they are the epoch.
/// @pre micro_batches divides batch, 0 ≤ micro < micro_batches.
struct MicroBatchSlice {
  int begin = 0, end = 0;  ///< Positions within the step's batch.
};
MicroBatchSlice MicroBatchOf(int batch, int micro_batches, int micro);

}  // namespace graspkit::nets
