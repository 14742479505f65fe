#pragma once
/// @file
/// The c10d layer of data-parallel training (private to graspkit::nets): the TCPStore
/// rendezvous, the start-up checks between ranks, and the collectives TrainDetector needs, on
/// ProcessGroupGloo (CPU tensors) or ProcessGroupNCCL (CUDA tensors, where the LibTorch has it). Every failure is a one-line std::runtime_error that names the
/// rank and the cause (the master address, the lost rank, the differing option).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/types.h>

#include "graspkit/nets/distributed.h"
#include "graspkit/nets/labeled_image.h"

namespace graspkit::nets {

/// A fingerprint of a training set: its order, names, ids, sizes, labels and pixels (CRC-32 of
/// each image's bytes folded into a 64-bit hash). Ranks given other data differ here.
std::uint64_t TrainingDataHash(const std::vector<LabeledImage>& images);

class DataParallel {
 public:
  /// What the ranks must agree on before training: the model and train configurations as JSON
  /// (compared key by key), the data's fingerprint and size.
  struct Agreement {
    std::string options_json;  ///< A JSON object; a difference is reported by its first key.
    std::uint64_t data_hash = 0;
    std::int64_t data_images = 0;
  };

  /// Rendezvous through a TCPStore at env.master_addr:master_port (rank 0 hosts it unless
  /// env.use_agent_store), the agreement check (every rank reports a mismatch), then the Gloo
  /// process group. Waits at most env.timeout_s for each stage.
  /// @throws std::runtime_error: the master unreachable ("cannot reach the rendezvous at
  ///   127.0.0.1:29500 within 5 s"), the port taken on rank 0, a rank that did not join, options
  ///   or data that differ between ranks.
  /// `device` is where the tensors to reduce live: the CPU (Gloo), or a GPU (NCCL, where HasNccl()).
  static std::unique_ptr<DataParallel> Connect(const DistributedEnv& env, const Agreement& agreement,
                                               const torch::Device& device);
  /// Whether this build has LibTorch's NCCL backend (a CUDA LibTorch with c10d's NCCL headers):
  /// data-parallel training on GPUs. Debian's CPU LibTorch has not.
  static bool HasNccl();
  ~DataParallel();

  int rank() const;
  int world_size() const;

  /// Sums each tensor over the ranks, in place. The tensors are flattened by dtype into buckets
  /// (at most ~16 MiB each), all of them sent before any is waited for.
  /// @throws std::runtime_error naming the lost rank when a peer stops answering.
  void AllReduceSum(const std::vector<torch::Tensor>& tensors);
  /// Overwrites each tensor with rank 0's, in place (flattened by dtype).
  void Broadcast(const std::vector<torch::Tensor>& tensors);
  /// Waits for every rank.
  void Barrier();

 private:
  struct Impl;
  explicit DataParallel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspkit::nets
