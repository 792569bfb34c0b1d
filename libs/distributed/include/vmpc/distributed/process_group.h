#pragma once
/// Data-parallel training on LibTorch's own distributed engine: c10d process
/// groups (Gloo on CPU; written against LibTorch 1.13, Debian 12's, where
/// c10d lives in torch/csrc/distributed/c10d and ProcessGroupGloo takes a
/// Store, rank, size and Options — the 2.0 API moved it behind c10d::Backend).
/// Launch conventions are PyTorch's, so torchrun-style launchers and cluster
/// schedulers work:
///
///   RANK=0 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=29500 vmpc train-predictor ...
///   RANK=1 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=29500 vmpc train-predictor ...
///
/// or, on one machine, a file store (`distributed.file_store`) instead of TCP.
///
///   auto pg = ProcessGroup::Create(FromEnvironment());
///   pg->BroadcastParameters(model);     // rank 0's weights everywhere
///   loss.backward(); pg->AllReduceGradients(model); optimizer.step();
///
/// c10d's headers stay inside this library.
#include <cstddef>
#include <memory>
#include <string>

namespace torch::nn {
class Module;
}

namespace vmpc::distributed {

struct DistributedOptions {
  int rank = 0;
  int world_size = 1;
  int local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  /// Non-empty: rendezvous through this file (one machine, no ports) instead of TCP.
  std::string file_store;
  /// A collective (or the rendezvous) that does not complete in this time
  /// fails with an error instead of hanging: a rank died or never started.
  double timeout_s = 300;
  /// Gradients are flattened into buckets of about this size (MiB) per all-reduce.
  double bucket_mb = 25;
  bool enabled() const { return world_size > 1; }
  std::size_t bucket_bytes() const { return static_cast<std::size_t>(bucket_mb * (1 << 20)); }
};

/// The config's [distributed] keys, once (vmpc/config/fields.h); the ranks
/// and the master's address come from the environment (FromEnvironment).
template <class V>
void VisitFields(V& v, DistributedOptions& o) {
  v("distributed.file_store", o.file_store);
  v("distributed.timeout_s", o.timeout_s);
  v("distributed.bucket_mb", o.bucket_mb);
}

/// Reads RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT over `base`
/// (absent variables keep base's values).  @throws vmpc::Error naming the
/// variable when one is not a number or out of range.
DistributedOptions FromEnvironment(DistributedOptions base = {});

class ProcessGroup {
 public:
  /// Joins the group (blocks until every rank has joined or the timeout).
  /// @throws vmpc::Error naming the rank, the address and what to check.
  static std::unique_ptr<ProcessGroup> Create(const DistributedOptions& options);
  ~ProcessGroup();

  int rank() const;
  int world_size() const;
  /// Rank 0's parameters and buffers, copied to every rank.
  void BroadcastParameters(torch::nn::Module& module);
  /// Every parameter's gradient summed over the ranks and divided by the
  /// world size, in buckets (a parameter without a gradient counts as zero).
  void AllReduceGradients(torch::nn::Module& module);
  /// True on every rank if `flag` is true on any (a stop, a NaN loss).
  bool AnyTrue(bool flag);
  void Barrier();
  /// Time spent in collectives so far, s.
  double communication_seconds() const;

 private:
  struct State;
  explicit ProcessGroup(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace vmpc::distributed
