#pragma once
/// `vmpc collect`: exploration episodes on a robot, one HDF5 file each.
///
/// Trajectory i depends only on (seed, i), so any number of workers (or
/// shards on other machines) writes the same bytes.  Resumable: complete
/// files are kept, missing ones filled in; a directory written with another
/// config (its `config_hash`) is refused.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "vmpc/config/fields.h"
#include "vmpc/robot/exploration.h"
#include "vmpc/robot/robot.h"

namespace vmpc::data_collection {

struct CollectOptions {
  std::string out_dir;
  std::int64_t num_trajectories = 100;
  int workers = 1;
  std::uint64_t seed = 0;
  /// This process writes the indices i with i % shard_count == shard_index.
  int shard_index = 0;
  int shard_count = 1;
  robot::ExplorationOptions explore;
  /// Interaction-dense data (the anchors' displacement_threshold, sim only):
  /// > 0 re-draws trajectory i (attempts 1, 2, ... of RecordEpisode) until an
  /// object moved at least this far (m); after max_attempts the last attempt
  /// is stored as it is (counted in CollectSummary::below_threshold).
  double min_object_displacement = 0;
  int max_attempts = 10;
  bool reflex = false;
  std::string config_hash;
  /// Written as <out_dir>/config.toml once the directory passed the resume
  /// check (never over the config of a directory that is refused).
  std::string effective_config;
  /// Makes a robot; called once in each worker thread (a simulated robot's
  /// GL context belongs to the thread that made it).
  std::function<std::unique_ptr<robot::Robot>()> make_robot;
  /// Set (e.g. by SIGINT) to stop after the trajectories in flight.
  const std::atomic<bool>* stop = nullptr;
  bool show_progress = true;
};

/// The config's [collect] keys, once (vmpc/config/fields.h).  The data's
/// config hash covers what shapes the trajectories (the seed, the redraws);
/// the count and the workers are kRunOnly: more trajectories, or more
/// workers, extend the same data set.
template <class V>
void VisitFields(V& v, CollectOptions& o) {
  v("collect.seed", o.seed);
  v("collect.min_object_displacement", o.min_object_displacement);
  v("collect.max_attempts", o.max_attempts);
  v("collect.trajectories", o.num_trajectories, kRunOnly);
  v("collect.workers", o.workers, kRunOnly);
}

struct CollectSummary {
  std::int64_t requested = 0;  ///< indices in this shard
  std::int64_t written = 0;
  std::int64_t kept = 0;       ///< already complete
  std::int64_t failed = 0;     ///< ended early (not stored)
  std::int64_t moved = 0;      ///< written trajectories in which an object moved > 2 cm
  std::int64_t grasped = 0;    ///< written trajectories with a grasp
  std::int64_t redrawn = 0;    ///< attempts discarded for min_object_displacement
  std::int64_t below_threshold = 0;  ///< stored after max_attempts without the displacement
  double seconds = 0;
  bool interrupted = false;
  std::string Report() const;
};

/// @throws vmpc::Error on bad options or a directory from another config.
CollectSummary Collect(const CollectOptions& options);

/// Parses "i/n" (0 <= i < n).  @throws vmpc::Error naming the flag.
void ParseShard(const std::string& text, int& index, int& count);

}  // namespace vmpc::data_collection
