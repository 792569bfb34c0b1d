#pragma once
/// A directory of trajectories: which files are valid, a deterministic
/// train/validation split, and the normalisation statistics.
///
///   auto index = vmpc::dataset::IndexDataset("data/push");
///   auto split = vmpc::dataset::SplitByName(index, 0.1);
///   auto stats = vmpc::dataset::ComputeNormStats(index, split.train);
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "vmpc/dataset/io.h"

namespace vmpc::dataset {

struct DatasetIndex {
  std::string dir;
  std::vector<TrajectoryInfo> trajectories;  ///< valid files, sorted by name
  /// Files that look like trajectories but failed validation: (path, reason).
  std::vector<std::pair<std::string, std::string>> invalid;
  /// Leftover temporaries of interrupted writes (ignored).
  std::vector<std::string> partial;
};

/// Lists and validates every `traj_*.h5` in `dir` (not recursive).  Invalid
/// files are reported with a warning and skipped; so are files whose cameras
/// or image size differ from the first valid one.
/// @throws vmpc::Error if `dir` is not a directory.
DatasetIndex IndexDataset(const std::string& dir);

struct Split {
  std::vector<std::size_t> train;       ///< indices into DatasetIndex::trajectories
  std::vector<std::size_t> validation;
};

/// Deterministic split by file name: a file's side depends only on its name,
/// so it never changes when the dataset grows.  A dataset with at least two
/// trajectories always gets at least one of each.
Split SplitByName(const DatasetIndex& index, double validation_fraction);

/// Mean and standard deviation of actions and states (per dimension).
struct NormStats {
  std::array<double, kActionDim> action_mean{};
  std::array<double, kActionDim> action_std{};
  std::array<double, kStateDim> state_mean{};
  std::array<double, kStateDim> state_std{};
};
/// Over the given trajectories; a constant dimension gets std 1, so that
/// normalising it is the identity shift.
NormStats ComputeNormStats(const DatasetIndex& index, const std::vector<std::size_t>& which);

/// Over trajectories of several directories pooled (every step counts once).
struct StatsPart {
  const DatasetIndex* index = nullptr;
  std::vector<std::size_t> trajectories;
};
NormStats ComputeNormStats(const std::vector<StatsPart>& parts);

}  // namespace vmpc::dataset
