#include "vmpc/dataset/loader.h"

#include <torch/types.h>

#include <algorithm>
#include <chrono>

#include "vmpc/core/error.h"
#include "vmpc/core/random.h"
#include "vmpc/dataset/io.h"

namespace vmpc::dataset {

SequenceLoader::SequenceLoader(std::vector<LoaderSource> sources, LoaderOptions options)
    : sources_(std::move(sources)), options_(options) {
  const int L = options_.window_length;
  VMPC_CHECK(L >= 2, "loader window_length must be >= 2, got ", L);
  VMPC_CHECK(options_.batch_size >= 1, "loader batch_size must be >= 1, got ", options_.batch_size);
  VMPC_CHECK(options_.num_threads >= 0 && options_.num_threads <= 64,
             "train.loader_threads must be in [0, 64], got ", options_.num_threads);
  VMPC_CHECK(options_.prefetch >= 1, "loader prefetch must be >= 1, got ", options_.prefetch);
  VMPC_CHECK(options_.shard_count >= 1 && options_.shard_rank >= 0 && options_.shard_rank < options_.shard_count,
             "loader shard ", options_.shard_rank, "/", options_.shard_count, " is not a valid rank/world size");
  VMPC_CHECK(!sources_.empty(), "the loader needs at least one dataset");
  double total = 0;
  bool all_objects = true;
  int objects = -1;
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    const LoaderSource& src = sources_[s];
    VMPC_CHECK(src.index != nullptr, "loader source ", s, " has no index");
    VMPC_CHECK(src.weight > 0, src.index->dir, ": dataset weight must be > 0, got ", src.weight);
    VMPC_CHECK(!src.trajectories.empty(), src.index->dir, ": no trajectories to load from (is the split empty?)");
    for (std::size_t i : src.trajectories) {
      VMPC_CHECK(i < src.index->trajectories.size(), src.index->dir, ": trajectory ", i, " is not in the index");
      const TrajectoryInfo& info = src.index->trajectories[i];
      VMPC_CHECK(info.dims.T >= L, info.path, ": has ", info.dims.T, " frames, fewer than the window length ", L);
      if (cameras_ == 0) {
        cameras_ = info.dims.C;
        height_ = info.dims.H;
        width_ = info.dims.W;
      }
      VMPC_CHECK(info.dims.C == cameras_ && info.dims.H == height_ && info.dims.W == width_, info.path, ": has ",
                 info.dims.C, " cameras at ", info.dims.H, "×", info.dims.W, " but the first dataset has ", cameras_,
                 " at ", height_, "×", width_, "; mixed datasets must share cameras and image size");
      if (!info.has_objects) all_objects = false;
      if (objects < 0) objects = info.dims.N;
      if (info.dims.N != objects) all_objects = false;
    }
    total += src.weight;
    cumulative_weight_.push_back(total);
  }
  for (double& w : cumulative_weight_) w /= total;
  objects_ = all_objects ? objects : 0;
}

SequenceLoader::~SequenceLoader() { StopWorkers(); }

std::int64_t SequenceLoader::BatchNumber(std::int64_t ordinal) const {
  return ordinal * options_.shard_count + options_.shard_rank;
}

void SequenceLoader::SeekTo(std::int64_t next_k) {
  VMPC_CHECK(!started_, "SequenceLoader::SeekTo must come before the first Next()");
  VMPC_CHECK(next_k >= 0, "SeekTo: batch number must be >= 0, got ", next_k);
  next_ordinal_ = claimed_ordinal_ = (next_k + options_.shard_count - 1 - options_.shard_rank) / options_.shard_count;
}

namespace {

// HWC uint8 frames (each C cameras) -> CHW float in [0, 1]
void ToFloatImages(const std::uint8_t* in, int frames, int C, std::size_t hw, float* out) {
  for (int t = 0; t < frames; ++t)
    for (int c = 0; c < C; ++c) {
      const std::uint8_t* src = in + ((static_cast<std::size_t>(t) * C + c) * hw) * 3;
      float* dst = out + (static_cast<std::size_t>(t) * C + c) * 3 * hw;
      for (std::size_t p = 0; p < hw; ++p)
        for (int ch = 0; ch < 3; ++ch) dst[ch * hw + p] = src[p * 3 + ch] * (1.0f / 255.0f);
    }
}

}  // namespace

Batch SequenceLoader::Get(std::int64_t k) const {
  const int B = options_.batch_size, L = options_.window_length;
  const int C = cameras_, H = height_, W = width_, N = objects_;
  const bool pick = static_cast<bool>(options_.pick_frames);
  Batch batch;
  batch.index = k;
  if (!pick) batch.images = torch::empty({B, L, C, 3, H, W}, torch::kFloat32);
  batch.actions = torch::empty({B, L - 1, kActionDim}, torch::kFloat32);
  batch.states = torch::empty({B, L, kStateDim}, torch::kFloat32);
  if (N > 0) batch.obj_pixels = torch::empty({B, L, C, N, 2}, torch::kFloat32);

  Rng rng(DeriveSeed(options_.seed, {static_cast<std::uint64_t>(k)}));
  TrajectoryWindow w;
  std::vector<std::uint8_t> picked_images;
  const std::size_t hw = static_cast<std::size_t>(H) * W;
  for (int b = 0; b < B; ++b) {
    // draw the source by weight, then a trajectory and an offset uniformly
    const double u = rng.Uniform();
    int s = 0;
    while (s + 1 < static_cast<int>(sources_.size()) && u >= cumulative_weight_[s]) ++s;
    const LoaderSource& src = sources_[s];
    const std::size_t ti = src.trajectories[rng.Int(0, static_cast<std::int64_t>(src.trajectories.size()) - 1)];
    const TrajectoryInfo& info = src.index->trajectories[ti];
    const int t0 = static_cast<int>(rng.Int(0, info.dims.T - L));
    batch.origins.push_back({s, ti, t0});
    ReadWindow(info, t0, L, w, /*with_images=*/!pick);
    if (N > 0) std::copy(w.obj_pixels.begin(), w.obj_pixels.end(), batch.obj_pixels[b].data_ptr<float>());
    if (pick) {
      std::vector<int> frames = options_.pick_frames(k, b, N > 0 ? batch.obj_pixels[b] : at::Tensor());
      VMPC_CHECK(!frames.empty(), "the loader's pick_frames returned no frames for example ", b, " of batch ", k);
      VMPC_CHECK(b == 0 || frames.size() == batch.picked.front().size(), "the loader's pick_frames returned ",
                 frames.size(), " frames for example ", b, " of batch ", k, " but ", batch.picked.front().size(),
                 " for example 0; every example needs as many");
      std::vector<int> in_file;  // the frames' indices in the trajectory
      for (const int f : frames) {
        VMPC_CHECK(f >= 0 && f < L, "the loader's pick_frames returned frame ", f, " for example ", b, " of batch ", k,
                   "; frames of a window are in [0, ", L, ")");
        in_file.push_back(t0 + f);
      }
      ReadFrames(info, in_file, picked_images);
      if (b == 0) batch.images = torch::empty({B, static_cast<int64_t>(frames.size()), C, 3, H, W}, torch::kFloat32);
      ToFloatImages(picked_images.data(), static_cast<int>(frames.size()), C, hw, batch.images[b].data_ptr<float>());
      batch.picked.push_back(std::move(frames));
    } else {
      ToFloatImages(w.images.data(), L, C, hw, batch.images[b].data_ptr<float>());
    }
    std::copy(w.actions.begin(), w.actions.end(), batch.actions[b].data_ptr<float>());
    std::copy(w.states.begin(), w.states.end(), batch.states[b].data_ptr<float>());
  }
  return batch;
}

void SequenceLoader::StartWorkers() {
  started_ = true;
  for (int i = 0; i < options_.num_threads; ++i) workers_.emplace_back([this] { Work(); });
}

void SequenceLoader::StopWorkers() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto& t : workers_) t.join();
  workers_.clear();
}

void SequenceLoader::Work() {
  for (;;) {
    std::int64_t ordinal;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || claimed_ordinal_ < next_ordinal_ + options_.prefetch; });
      if (stop_) return;
      ordinal = claimed_ordinal_++;
    }
    Ready ready;
    try {
      ready.batch = Get(BatchNumber(ordinal));
    } catch (const std::exception& e) {
      ready.error = e.what();  // Next() rethrows it in the consumer's thread
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ready_.emplace(ordinal, std::move(ready));
    }
    cv_.notify_all();
  }
}

Batch SequenceLoader::Next() {
  const auto start = std::chrono::steady_clock::now();
  const auto waited = [&] {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    wait_seconds_.store(wait_seconds_.load() + s);  // Next() runs on one thread: no lost update
  };
  if (options_.num_threads == 0) {
    started_ = true;
    Batch batch = Get(BatchNumber(next_ordinal_++));
    waited();
    return batch;
  }
  if (!started_) StartWorkers();
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [&] { return ready_.count(next_ordinal_) > 0; });
  Ready ready = std::move(ready_.at(next_ordinal_));
  ready_.erase(next_ordinal_);
  ++next_ordinal_;
  lock.unlock();
  cv_.notify_all();
  waited();
  VMPC_CHECK(ready.error.empty(), "the data loader failed reading batch ", BatchNumber(next_ordinal_ - 1), ": ",
             ready.error);
  return std::move(ready.batch);
}

double SequenceLoader::wait_seconds() const { return wait_seconds_.load(); }

}  // namespace vmpc::dataset
