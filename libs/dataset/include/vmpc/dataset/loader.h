#pragma once
/// Random training windows of L consecutive frames, read on background
/// threads (docs/design.md section 8 layout):
///   images     [B, L, V, 3, H, W] float32 in [0, 1]
///   actions    [B, L-1, 4]
///   states     [B, L, 5]
///   obj_pixels [B, L, V, N, 2]   (defined only when every source has objects
///                                 with the same N)
///
///   vmpc::dataset::LoaderOptions opts;          // L = 17, B = 16
///   opts.seed = cfg.seed;
///   vmpc::dataset::SequenceLoader loader({{&index, split.train, 1.0}}, opts);
///   auto batch = loader.Next();
///
/// Batch k depends only on (seed, k): the same seed gives the same windows
/// whatever the number of threads.
///
/// A trainer that uses only a few frames of each window (the registration
/// trainer: two per camera) names them with LoaderOptions::pick_frames, and
/// only those are read, inflated and converted.
#include <ATen/core/Tensor.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "vmpc/dataset/index.h"

namespace vmpc::dataset {

/// Which frames of a window to read the images of: called with the batch
/// number k, the example b in the batch and the window's obj_pixels
/// [L, V, N, 2] (undefined without objects); returns frame indices in [0, L)
/// (any order, repeats allowed), as many for every example.  It must depend on
/// nothing else, so that batch k stays a function of (seed, k); it may run on
/// the loader's threads at once.
using FramePicker = std::function<std::vector<int>(std::int64_t k, int b, const at::Tensor& obj_pixels)>;

struct LoaderOptions {
  int window_length = 17;  ///< L: context 2 + horizon 15
  int batch_size = 16;     ///< B
  std::uint64_t seed = 0;
  int num_threads = 2;     ///< background readers; 0 = read in Next()
  int prefetch = 4;        ///< batches read ahead
  /// Rank and world size for data-parallel training: rank r draws only the
  /// batches k with k % world_size == r.
  int shard_rank = 0;
  int shard_count = 1;
  /// Set: Batch::images holds only the picked frames of each example,
  /// [B, P, V, 3, H, W] in the order picked (Batch::picked says which);
  /// actions, states and obj_pixels stay whole windows.
  FramePicker pick_frames;
};

/// Trajectories of one dataset directory and the weight of that directory in
/// the mix (the weights of all sources are normalised).
struct LoaderSource {
  const DatasetIndex* index = nullptr;
  std::vector<std::size_t> trajectories;
  double weight = 1.0;
};

/// Where a window came from.
struct WindowOrigin {
  int source = 0;
  std::size_t trajectory = 0;  ///< index into the source's DatasetIndex
  int t0 = 0;
};

struct Batch {
  std::int64_t index = 0;  ///< k: the batch number
  at::Tensor images, actions, states, obj_pixels;
  std::vector<WindowOrigin> origins;
  /// With LoaderOptions::pick_frames: per example, the window frames that
  /// images holds, in order (empty otherwise).
  std::vector<std::vector<int>> picked;
};

class SequenceLoader {
 public:
  /// @throws vmpc::Error if a source is empty, a trajectory is shorter than L,
  /// the weights are not positive, or the sources' cameras/image sizes differ.
  SequenceLoader(std::vector<LoaderSource> sources, LoaderOptions options);
  ~SequenceLoader();
  SequenceLoader(const SequenceLoader&) = delete;
  SequenceLoader& operator=(const SequenceLoader&) = delete;

  /// The next batch in order (0, 1, 2, ... for this shard).
  Batch Next();
  /// Batch k read synchronously (evaluation, tests); does not move Next().
  Batch Get(std::int64_t k) const;

  /// Continues with batch number `k` (resume).  Call before the first Next().
  void SeekTo(std::int64_t next_k);
  /// Seconds Next() has spent so far waiting for its batch (blocked on the
  /// readers; with num_threads = 0, reading it): the time a trainer lost to
  /// its data.  Safe to call from any thread.
  double wait_seconds() const;

  int num_cameras() const { return cameras_; }
  int num_objects() const { return objects_; }  ///< N, or 0 without obj_pixels
  const LoaderOptions& options() const { return options_; }

 private:
  void StartWorkers();
  void StopWorkers();
  void Work();
  std::int64_t BatchNumber(std::int64_t ordinal) const;

  std::vector<LoaderSource> sources_;
  std::vector<double> cumulative_weight_;
  LoaderOptions options_;
  int cameras_ = 0, height_ = 0, width_ = 0, objects_ = 0;

  // ordinal o -> batch number k = o * shard_count + shard_rank
  std::int64_t next_ordinal_ = 0;
  std::int64_t claimed_ordinal_ = 0;
  struct Ready {
    Batch batch;
    std::string error;
  };
  std::map<std::int64_t, Ready> ready_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  bool started_ = false;
  std::atomic<double> wait_seconds_{0.0};
  std::vector<std::thread> workers_;
};

}  // namespace vmpc::dataset
