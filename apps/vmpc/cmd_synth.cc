// vmpc synth: a synthetic dataset of coloured squares, in the trajectory
// schema, for tests and smoke runs.
#include <chrono>
#include <filesystem>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "vmpc/config/fields.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/log.h"
#include "vmpc/dataset/io.h"
#include "vmpc/dataset/synth.h"

namespace vmpc::app {
namespace {
namespace fs = std::filesystem;
using dataset::SynthOptions;

SynthOptions ReadSynthOptions(ConfigReader& cfg) {
  SynthOptions o;
  ReadFields(cfg, o);
  dataset::ValidateSynthOptions(o);
  return o;
}

struct SynthFlags {
  CommonFlags common;
  std::string out;
};

int RunSynth(const SynthFlags& flags) {
  ConfigReader cfg = StartCommand(flags.common);
  const int n = cfg.Get("synth.trajectories", 16);
  const SynthOptions opts = ReadSynthOptions(cfg);
  cfg.CheckAllUsed();
  VMPC_CHECK(n >= 1 && n <= 100000000, "--trajectories must be in [1, 100000000], got ", n);

  auto log = Logger("synth");
  MakeDirs(flags.out);
  const std::string hash = dataset::SynthConfigHash(opts);
  const auto start = std::chrono::steady_clock::now();
  int written = 0, skipped = 0;
  for (const auto& entry : fs::directory_iterator(flags.out))
    if (IsPartialName(entry.path().filename().string())) fs::remove(entry.path());
  for (int i = 0; i < n; ++i) {
    const std::string path = (fs::path(flags.out) / dataset::TrajectoryFileName(i)).string();
    if (fs::exists(path)) {
      // resume: keep complete files, but never mix two configs in one directory
      const auto info = dataset::ReadTrajectoryInfo(path);
      VMPC_CHECK(info.meta.config_hash == hash && info.meta.seed == opts.seed, path,
                 " was written with another synth config or seed (config_hash ", info.meta.config_hash, ", seed ",
                 info.meta.seed, "; this run: ", hash, ", seed ", opts.seed,
                 "); write to a new --out directory or use the same config");
      ++skipped;
      continue;
    }
    dataset::WriteTrajectory(path, dataset::SynthTrajectory(opts, i));
    ++written;
  }
  WriteTextFile((fs::path(flags.out) / "config.toml").string(), cfg.EffectiveToml());
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  log->info("{}: wrote {} trajectories, kept {} already there, {:.2f} s", flags.out, written, skipped, secs);
  std::cout << "synth: " << written << " written, " << skipped << " kept, in " << flags.out << "\n";
  return 0;
}

}  // namespace

Runner AddSynth(CLI::App& app) {
  auto flags = std::make_shared<SynthFlags>();
  CLI::App* cmd = app.add_subcommand("synth", "write a synthetic dataset (coloured squares) for tests and smoke runs");
  AddCommonFlags(cmd, flags->common, "");
  cmd->add_option("--out", flags->out, "output directory")->required();
  AddKeyFlag<int>(cmd, flags->common, "--trajectories", "synth.trajectories", "number of trajectories");
  AddKeyFlag<std::int64_t>(cmd, flags->common, "--seed", "synth.seed", "seed");
  AddKeyFlag<int>(cmd, flags->common, "--cameras", "synth.num_cameras", "1 or 2 cameras");
  return [flags] { return RunSynth(*flags); };
}

}  // namespace vmpc::app
