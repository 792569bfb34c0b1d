// Loader throughput: windows/s of L = 17 at 48×64 with 2 cameras, for 0
// (synchronous), 1 and 2 background threads; and the registration trainer's
// read — whole 31-frame windows against the 4 frames of its two pairs
// (LoaderOptions::pick_frames), synchronous, in the same run.
//
//   build/bin/bench_loader [--trajectories 64] [--batches 40] [--dir DIR]
//
// DIR (default /tmp/vmpc_bench_loader) must be new, empty or one this bench
// wrote before (it leaves a marker file there): the synthetic trajectories
// overwrite traj_000000.h5, ... and would destroy a data set.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "vmpc/core/fs.h"
#include "vmpc/dataset/loader.h"
#include "vmpc/dataset/synth.h"
#include "vmpc/runtime/runtime.h"

using namespace vmpc;

int main(int argc, char** argv) {
  int trajectories = 64, batches = 40;
  std::string dir = "/tmp/vmpc_bench_loader";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--trajectories")) trajectories = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--batches")) batches = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
  }
  ProcessOptions process;
  process.log_level = "warn";
  SetUpProcess(process);

  const std::string marker = dir + "/.vmpc_bench_loader";
  if (std::filesystem::is_directory(dir) && !std::filesystem::is_empty(dir) && !std::filesystem::exists(marker)) {
    std::fprintf(stderr,
                 "bench_loader: --dir %s holds files this bench did not write; it overwrites traj_000000.h5, ... "
                 "with synthetic trajectories: give a new or empty directory\n",
                 dir.c_str());
    return 2;
  }
  dataset::SynthOptions synth;
  synth.num_cameras = 2;
  MakeDirs(dir);
  WriteTextFile(marker, "written by bench_loader: synthetic trajectories, safe to delete\n");
  for (int i = 0; i < trajectories; ++i) {
    const std::string path = dir + "/" + dataset::TrajectoryFileName(i);
    dataset::WriteTrajectory(path, dataset::SynthTrajectory(synth, i));
  }
  const auto index = dataset::IndexDataset(dir);
  std::vector<std::size_t> all(index.trajectories.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;

  std::printf("loader throughput: %d trajectories, 2 cameras, 48x64, L = 17, batch 16, %d batches\n\n",
              trajectories, batches);
  std::printf("| threads | windows/s | batches/s | ms/batch |\n|---:|---:|---:|---:|\n");
  for (int threads : {0, 1, 2}) {
    dataset::LoaderOptions opts;
    opts.num_threads = threads;
    opts.seed = 1;
    dataset::SequenceLoader loader({{&index, all, 1.0}}, opts);
    loader.Next();  // warm up (file cache, threads)
    const auto start = std::chrono::steady_clock::now();
    for (int b = 0; b < batches; ++b) loader.Next();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("| %d%s | %.0f | %.1f | %.1f |\n", threads, threads == 0 ? " (in Next)" : "", batches * 16 / s,
                batches / s, 1000 * s / batches);
  }

  std::printf("\nregistration reads: L = 31 (whole trajectories), batch 16, synchronous, %d batches\n\n", batches);
  std::printf("| frames read per window | windows/s | ms/batch |\n|---|---:|---:|\n");
  for (const bool pick : {false, true}) {
    dataset::LoaderOptions opts;
    opts.window_length = 31;
    opts.num_threads = 0;
    opts.seed = 1;
    if (pick)  // a pair (t, t + h) per camera, as the registration trainer draws them
      opts.pick_frames = [](std::int64_t k, int b, const at::Tensor&) {
        const int t = static_cast<int>((k * 7 + b * 3) % 23);
        return std::vector<int>{t, t + 8, t + 1, t + 5};
      };
    dataset::SequenceLoader loader({{&index, all, 1.0}}, opts);
    loader.Next();
    const auto start = std::chrono::steady_clock::now();
    for (int b = 0; b < batches; ++b) loader.Next();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("| %s | %.0f | %.1f |\n", pick ? "4 (pick_frames)" : "31 (whole window)", batches * 16 / s,
                1000 * s / batches);
  }
  return 0;
}
