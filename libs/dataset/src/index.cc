#include "vmpc/dataset/index.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/hash.h"
#include "vmpc/core/log.h"

namespace vmpc::dataset {
namespace fs = std::filesystem;

DatasetIndex IndexDataset(const std::string& dir) {
  VMPC_CHECK(fs::is_directory(dir), "dataset directory ", dir, " does not exist or is not a directory");
  DatasetIndex index;
  index.dir = dir;
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (IsPartialName(name))
      index.partial.push_back(entry.path().string());
    else if (TrajectoryIndexFromName(name) >= 0)
      names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  auto log = Logger("dataset");
  for (const auto& name : names) {
    const std::string path = (fs::path(dir) / name).string();
    try {
      TrajectoryInfo info = ReadTrajectoryInfo(path);
      if (!index.trajectories.empty()) {
        const TrajectoryInfo& first = index.trajectories.front();
        VMPC_CHECK(info.meta.camera_names == first.meta.camera_names, path,
                   ": cameras differ from the rest of the dataset (first file: ", first.path, ")");
        VMPC_CHECK(info.dims.H == first.dims.H && info.dims.W == first.dims.W, path, ": image size ",
                   info.dims.H, "×", info.dims.W, " differs from ", first.dims.H, "×", first.dims.W, " in ",
                   first.path);
      }
      index.trajectories.push_back(std::move(info));
    } catch (const Error& e) {
      log->warn("skipping invalid trajectory: {}", e.what());
      index.invalid.emplace_back(path, e.what());
    }
  }
  if (!index.partial.empty())
    log->debug("{}: ignoring {} partial file(s) from interrupted writes", dir, index.partial.size());
  return index;
}

Split SplitByName(const DatasetIndex& index, double validation_fraction) {
  VMPC_CHECK(validation_fraction >= 0 && validation_fraction < 1, "validation_fraction must be in [0, 1), got ",
             validation_fraction);
  Split split;
  const std::size_t n = index.trajectories.size();
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string name = fs::path(index.trajectories[i].path).filename().string();
    u[i] = static_cast<double>(Fnv1a64(name) % 1000003) / 1000003.0;
    (u[i] < validation_fraction ? split.validation : split.train).push_back(i);
  }
  // tiny datasets: keep both sides non-empty by moving the closest file over
  auto move_closest = [&](std::vector<std::size_t>& from, std::vector<std::size_t>& to, bool lowest) {
    auto it = std::min_element(from.begin(), from.end(), [&](auto a, auto b) { return lowest ? u[a] < u[b] : u[a] > u[b]; });
    to.push_back(*it);
    from.erase(it);
    std::sort(to.begin(), to.end());
  };
  if (n >= 2 && validation_fraction > 0 && split.validation.empty()) move_closest(split.train, split.validation, true);
  if (n >= 2 && split.train.empty()) move_closest(split.validation, split.train, false);
  return split;
}

NormStats ComputeNormStats(const DatasetIndex& index, const std::vector<std::size_t>& which) {
  VMPC_CHECK(!which.empty(), index.dir, ": no trajectories to compute normalisation statistics from");
  return ComputeNormStats(std::vector<StatsPart>{{&index, which}});
}

NormStats ComputeNormStats(const std::vector<StatsPart>& parts) {
  std::array<double, kActionDim> as{}, aq{};
  std::array<double, kStateDim> ss{}, sq{};
  double na = 0, ns = 0;
  TrajectoryWindow w;
  std::vector<const TrajectoryInfo*> infos;
  for (const StatsPart& part : parts)
    for (std::size_t i : part.trajectories) infos.push_back(&part.index->trajectories.at(i));
  for (const TrajectoryInfo* info : infos) {
    const int T = info->dims.T;
    ReadWindow(*info, 0, T, w, /*with_images=*/false);
    for (int r = 0; r + 1 < T; ++r)
      for (int k = 0; k < kActionDim; ++k) {
        const double v = w.actions[r * kActionDim + k];
        as[k] += v;
        aq[k] += v * v;
      }
    for (int r = 0; r < T; ++r)
      for (int k = 0; k < kStateDim; ++k) {
        const double v = w.states[r * kStateDim + k];
        ss[k] += v;
        sq[k] += v * v;
      }
    na += T - 1;
    ns += T;
  }
  VMPC_CHECK(ns > 0, "no trajectories to compute normalisation statistics from");
  NormStats s;
  auto finish = [](double sum, double sumsq, double n, double& mean, double& std) {
    mean = sum / n;
    const double var = std::max(0.0, sumsq / n - mean * mean);
    std = std::sqrt(var) < 1e-6 ? 1.0 : std::sqrt(var);
  };
  for (int k = 0; k < kActionDim; ++k) finish(as[k], aq[k], na, s.action_mean[k], s.action_std[k]);
  for (int k = 0; k < kStateDim; ++k) finish(ss[k], sq[k], ns, s.state_mean[k], s.state_std[k]);
  return s;
}

}  // namespace vmpc::dataset
