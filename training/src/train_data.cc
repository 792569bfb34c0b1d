#include "vmpc/training/train_data.h"

#include <torch/torch.h>

#include <algorithm>

#include "vmpc/core/error.h"

namespace vmpc::training {

TrainData LoadTrainData(const std::vector<DataSource>& data, double validation_fraction) {
  VMPC_CHECK(!data.empty(), "--data: name at least one dataset directory");
  VMPC_CHECK(validation_fraction > 0 && validation_fraction < 1, "train.validation_fraction must be in (0, 1), got ",
             validation_fraction, ": validation needs trajectories that training never sees");
  TrainData out;
  out.shortest_trajectory = 1 << 30;
  for (const DataSource& d : data) {
    auto index = std::make_unique<dataset::DatasetIndex>(dataset::IndexDataset(d.dir));
    VMPC_CHECK(index->trajectories.size() >= 2, d.dir, ": needs at least 2 valid trajectories (train and validation), has ",
               index->trajectories.size(), " (see `vmpc inspect ", d.dir, "`)");
    for (const auto& t : index->trajectories) out.shortest_trajectory = std::min(out.shortest_trajectory, t.dims.T);
    const auto split = dataset::SplitByName(*index, validation_fraction);
    out.train.push_back({index.get(), split.train, d.weight});
    VMPC_CHECK(!split.validation.empty() && !split.train.empty(), d.dir, ": no trajectory left for ",
               split.train.empty() ? "training" : "validation", " at validation_fraction ", validation_fraction);
    out.validation.push_back({index.get(), split.validation, d.weight});
    out.indexes.push_back(std::move(index));
  }
  return out;
}

std::unique_ptr<dataset::SequenceLoader> MakeTrainLoader(const TrainData& data, int window_length, int batch_size,
                                                         std::uint64_t seed, int threads, int shard_rank,
                                                         int shard_count, std::int64_t step,
                                                         dataset::FramePicker pick) {
  dataset::LoaderOptions lo;
  lo.window_length = window_length;
  lo.batch_size = batch_size;
  lo.seed = seed;
  lo.num_threads = threads;
  lo.shard_rank = shard_rank;
  lo.shard_count = shard_count;
  lo.pick_frames = std::move(pick);
  auto loader = std::make_unique<dataset::SequenceLoader>(data.train, lo);
  loader->SeekTo(step * shard_count + shard_rank);
  return loader;
}

viz::Image TensorToImage(const at::Tensor& chw) {
  auto hwc = (chw.detach().clamp(0, 1) * 255).round().to(torch::kUInt8).permute({1, 2, 0}).contiguous().cpu();
  return viz::Image::FromRgb(static_cast<int>(hwc.size(0)), static_cast<int>(hwc.size(1)), hwc.data_ptr<uint8_t>());
}

}  // namespace vmpc::training
