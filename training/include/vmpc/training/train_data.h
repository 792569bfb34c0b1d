#pragma once
/// What both trainers need from the datasets: the indexed directories, their
/// train/validation split as loader sources, and pictures of tensors.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vmpc/dataset/loader.h"
#include "vmpc/viz/image.h"

namespace vmpc::training {

/// A dataset directory and its weight in the mix.
struct DataSource {
  std::string dir;
  double weight = 1.0;
};

struct TrainData {
  std::vector<std::unique_ptr<dataset::DatasetIndex>> indexes;  ///< owned; the sources point into them
  std::vector<dataset::LoaderSource> train, validation;
  int shortest_trajectory = 0;  ///< frames
  /// The first trajectory of the first directory (cameras, image size, action bounds).
  const dataset::TrajectoryInfo& first() const { return indexes.front()->trajectories.front(); }
};

/// Indexes and splits every directory by file name.
/// @throws vmpc::Error if a directory is missing or has fewer than 2 valid trajectories.
TrainData LoadTrainData(const std::vector<DataSource>& data, double validation_fraction);

/// The training loader of one data-parallel shard, positioned so that the
/// next batch is the one of `step`: step s trains batch s·count + rank (batch
/// s with one process), also after a resume.  `pick` (optional): read only
/// these frames of each window (dataset::LoaderOptions::pick_frames).
std::unique_ptr<dataset::SequenceLoader> MakeTrainLoader(const TrainData& data, int window_length, int batch_size,
                                                         std::uint64_t seed, int threads, int shard_rank,
                                                         int shard_count, std::int64_t step,
                                                         dataset::FramePicker pick = {});

/// A [3, H, W] float tensor in [0, 1] as an 8-bit image.
viz::Image TensorToImage(const at::Tensor& chw);

}  // namespace vmpc::training
