// Collection speed: trajectories per minute for 1 and 2 workers at the
// default settings (configs/collect/sim.toml defaults), and where the time
// goes (physics, rendering, writing).
//
//   build/bin/bench_collect [--trajectories 40]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "vmpc/data_collection/collector.h"
#include "vmpc/data_collection/recorder.h"
#include "vmpc/dataset/io.h"
#include "vmpc/runtime/runtime.h"
#include "vmpc/sim/sim_robot.h"

using namespace vmpc;
using Clock = std::chrono::steady_clock;

static double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int main(int argc, char** argv) {
  int n = 40;
  for (int i = 1; i + 1 < argc; i += 2)
    if (!std::strcmp(argv[i], "--trajectories")) n = std::atoi(argv[i + 1]);
  ProcessOptions process;
  process.log_level = "warn";
  SetUpProcess(process);
  const std::string dir = "/tmp/vmpc_bench_collect";
  std::filesystem::remove_all(dir);

  sim::SimRobotOptions opts;  // the defaults of configs/collect/sim.toml
  robot::ExplorationOptions explore;

  // the split, on one thread: physics alone, physics + rendering, writing
  sim::SimRobotOptions physics_only = opts;
  physics_only.render = false;
  auto robot = sim::MakeSimRobot(physics_only);
  auto t = Clock::now();
  for (int i = 0; i < n; ++i) data_collection::RecordEpisode(*robot, explore, 0, i, false, "b");
  const double physics = Since(t) / n;
  robot = sim::MakeSimRobot(opts);
  std::vector<dataset::Trajectory> episodes;
  t = Clock::now();
  for (int i = 0; i < n; ++i) episodes.push_back(data_collection::RecordEpisode(*robot, explore, 0, i, false, "b").trajectory);
  const double with_render = Since(t) / n;
  std::filesystem::create_directories(dir + "/w");
  t = Clock::now();
  for (int i = 0; i < n; ++i) dataset::WriteTrajectory(dir + "/w/" + dataset::TrajectoryFileName(i), episodes[i]);
  const double write = Since(t) / n;
  const double total = with_render + write;

  std::printf("collection: %d trajectories of 30 steps, 2 cameras rendered at %dx%d, stored 48x64\n\n", n,
              opts.scene.native_width, opts.scene.native_height);
  std::printf("| part | ms / trajectory | share |\n|---|---:|---:|\n");
  std::printf("| physics (MuJoCo, %d+%d sub-steps per action) | %.1f | %.0f%% |\n", opts.substeps, opts.settle_steps,
              1000 * physics, 100 * physics / total);
  std::printf("| rendering (EGL/llvmpipe, readback, area resize) | %.1f | %.0f%% |\n", 1000 * (with_render - physics),
              100 * (with_render - physics) / total);
  std::printf("| writing (HDF5, gzip) | %.1f | %.0f%% |\n\n", 1000 * write, 100 * write / total);

  std::printf("| workers | trajectories/min | 35,000 trajectories in |\n|---:|---:|---:|\n");
  for (int workers : {1, 2}) {
    data_collection::CollectOptions c;
    c.out_dir = dir + "/c" + std::to_string(workers);
    c.num_trajectories = n;
    c.workers = workers;
    c.explore = explore;
    c.config_hash = "bench";
    c.make_robot = [opts] { return sim::MakeSimRobot(opts); };
    c.show_progress = false;
    const auto s = data_collection::Collect(c);
    const double per_min = 60.0 * s.written / s.seconds;
    std::printf("| %d | %.0f | %.1f h |\n", workers, per_min, 35000 / per_min / 60);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
