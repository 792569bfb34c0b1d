#include "vmpc/data_collection/collector.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/log.h"
#include "vmpc/data_collection/progress.h"
#include "vmpc/data_collection/recorder.h"
#include "vmpc/dataset/io.h"

namespace vmpc::data_collection {
namespace fs = std::filesystem;

void ParseShard(const std::string& text, int& index, int& count) {
  int i = -1, n = -1;
  char tail = 0;
  VMPC_CHECK(std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &tail) == 2 && n >= 1 && i >= 0 && i < n, "--shard '", text,
             "' must be i/n with 0 <= i < n, e.g. --shard 0/4");
  index = i;
  count = n;
}

namespace {

// The directory's config hash, claimed by its first run (a file made whole
// and then linked into place, which fails if another run got there first): a
// run or a shard of another config is refused even before any trajectory of
// its own indices exists, so shards started together cannot mix two configs.
void ClaimConfigHash(const std::string& dir, const std::string& hash) {
  const std::string marker = (fs::path(dir) / ".vmpc.config_hash").string();
  if (!fs::exists(marker)) {
    const std::string temp = marker + ".partial-" + std::to_string(::getpid());
    {
      std::ofstream out(temp, std::ios::binary | std::ios::trunc);
      out << hash;
      VMPC_CHECK(out.flush().good(), "writing ", temp, " failed: ", std::strerror(errno));
    }
    const int rc = ::link(temp.c_str(), marker.c_str());
    const int link_errno = errno;
    ::unlink(temp.c_str());
    VMPC_CHECK(rc == 0 || link_errno == EEXIST, "writing ", marker, " failed: ", std::strerror(link_errno));
  }
  const std::string have = ReadTextFile(marker);
  VMPC_CHECK(have == hash, dir, " is being collected with another config (config_hash ", have, " in ", marker,
             ", this run ", hash, "); collect into a new --out directory, or rerun with the config saved in ", dir,
             "/config.toml");
}

}  // namespace

std::string CollectSummary::Report() const {
  char buf[512];
  const double w = written > 0 ? static_cast<double>(written) : 1.0;
  std::snprintf(buf, sizeof(buf),
                "%lld written, %lld kept (already complete), %lld failed%s in %.1f s (%.1f traj/min)\n"
                "object moved > 2 cm: %.0f%% of written trajectories; grasp: %.0f%%",
                static_cast<long long>(written), static_cast<long long>(kept), static_cast<long long>(failed),
                interrupted ? ", interrupted" : "", seconds, seconds > 0 ? 60.0 * written / seconds : 0.0,
                100.0 * moved / w, 100.0 * grasped / w);
  std::string out = buf;
  if (redrawn > 0 || below_threshold > 0) {
    std::snprintf(buf, sizeof(buf), "\nre-drawn (no object moved far enough): %lld attempts; stored without it: %lld",
                  static_cast<long long>(redrawn), static_cast<long long>(below_threshold));
    out += buf;
  }
  return out;
}

CollectSummary Collect(const CollectOptions& o) {
  VMPC_CHECK(!o.out_dir.empty(), "collect: --out is required");
  VMPC_CHECK(o.num_trajectories >= 1 && o.num_trajectories <= 100000000,
             "--trajectories must be in [1, 100000000], got ", o.num_trajectories);
  VMPC_CHECK(o.workers >= 1 && o.workers <= 64, "--workers must be in [1, 64], got ", o.workers);
  VMPC_CHECK(o.shard_count >= 1 && o.shard_index >= 0 && o.shard_index < o.shard_count, "invalid shard");
  VMPC_CHECK(static_cast<bool>(o.make_robot), "collect: no robot factory");
  VMPC_CHECK(std::isfinite(o.min_object_displacement) && o.min_object_displacement >= 0,
             "collect.min_object_displacement must be >= 0 m (0 = keep every trajectory), got ",
             o.min_object_displacement);
  VMPC_CHECK(o.max_attempts >= 1 && o.max_attempts <= 1000, "collect.max_attempts must be in [1, 1000], got ",
             o.max_attempts);
  robot::ValidateExploration(o.explore);
  MakeDirs(o.out_dir);
  RemoveStalePartials(o.out_dir);
  auto log = Logger("collect");

  // what is there already: complete files of the same config are kept
  CollectSummary summary;
  std::vector<std::int64_t> todo;
  for (std::int64_t i = o.shard_index; i < o.num_trajectories; i += o.shard_count) {
    ++summary.requested;
    const std::string path = (fs::path(o.out_dir) / dataset::TrajectoryFileName(i)).string();
    if (!fs::exists(path)) {
      todo.push_back(i);
      continue;
    }
    const dataset::TrajectoryInfo info = dataset::ReadTrajectoryInfo(path);
    VMPC_CHECK(info.meta.config_hash == o.config_hash, path, " was collected with another config (config_hash ",
               info.meta.config_hash, ", this run ", o.config_hash,
               "); collect into a new --out directory, or rerun with the config saved in ", o.out_dir, "/config.toml");
    ++summary.kept;
  }
  if (!o.config_hash.empty()) ClaimConfigHash(o.out_dir, o.config_hash);
  if (!o.effective_config.empty()) WriteTextFile((fs::path(o.out_dir) / "config.toml").string(), o.effective_config);
  log->info("{}: {} trajectories to collect, {} already complete, {} worker(s), seed {}", o.out_dir, todo.size(),
            summary.kept, o.workers, o.seed);

  const auto start = std::chrono::steady_clock::now();
  Progress progress("collect", static_cast<std::int64_t>(todo.size()), "traj");
  std::atomic<size_t> next{0};
  std::atomic<bool> failed_hard{false};
  std::mutex mutex;
  std::exception_ptr error;
  auto work = [&] {
    try {
      auto robot = o.make_robot();
      for (;;) {
        if ((o.stop && o.stop->load()) || failed_hard.load()) return;
        const size_t k = next.fetch_add(1);
        if (k >= todo.size()) return;
        const std::int64_t i = todo[k];
        // re-drawn while an episode that ran to its end moved no object far enough
        auto too_still = [&](const RecordedEpisode& e) {
          return o.min_object_displacement > 0 && e.stats.status == robot::StepStatus::kOk &&
                 e.stats.max_object_displacement < o.min_object_displacement;
        };
        int attempt = 0;
        RecordedEpisode ep = RecordEpisode(*robot, o.explore, o.seed, i, o.reflex, o.config_hash, attempt);
        while (too_still(ep) && attempt + 1 < o.max_attempts)
          ep = RecordEpisode(*robot, o.explore, o.seed, i, o.reflex, o.config_hash, ++attempt);
        std::lock_guard<std::mutex> lock(mutex);
        summary.redrawn += attempt;
        summary.below_threshold += too_still(ep);
        if (ep.stats.status != robot::StepStatus::kOk) {
          ++summary.failed;
          log->warn("trajectory {} ended early ({}: {}); not stored", i, robot::StatusName(ep.stats.status),
                    ep.stats.detail);
        } else {
          // writing under the lock keeps HDF5's own lock uncontended
          try {
            dataset::WriteTrajectory((fs::path(o.out_dir) / dataset::TrajectoryFileName(i)).string(), ep.trajectory);
          } catch (const Error& e) {  // a full disk, a directory gone read-only: say what is safe
            Fail(e.what(), "; ", summary.kept + summary.written, " of ", summary.requested, " trajectories are complete in ",
                 o.out_dir, ": free space (or fix the directory) and rerun the same command to collect the rest");
          }
          ++summary.written;
          summary.moved += ep.stats.max_object_displacement > 0.02;
          summary.grasped += ep.stats.grasp;
        }
        if (o.show_progress) progress.Add(1);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      failed_hard = true;
    }
  };
  std::vector<std::thread> threads;
  const int n_threads = std::min<int>(o.workers, std::max<size_t>(1, todo.size()));
  for (int w = 0; w < n_threads; ++w) threads.emplace_back(work);
  for (auto& t : threads) t.join();
  if (o.show_progress && !todo.empty()) progress.Finish();
  if (error) std::rethrow_exception(error);
  summary.interrupted = o.stop && o.stop->load();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace vmpc::data_collection
