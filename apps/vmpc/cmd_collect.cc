// vmpc collect: random-exploration trajectories from a robot, one HDF5 file each.
#include <signal.h>

#include <atomic>
#include <filesystem>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "robot_config.h"
#include "sim_config.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/log.h"
#include "vmpc/data_collection/collector.h"

namespace vmpc::app {
namespace {

struct CollectFlags {
  CommonFlags common;
  std::string out;
  std::string shard = "0/1";
};

int RunCollect(const CollectFlags& flags) {
  ConfigReader cfg = StartCommand(flags.common);

  // what shapes the data goes into the config hash; counts and workers do not
  const RobotSetup robot = ReadRobot(cfg, "collect.robot", StopFlag());
  data_collection::CollectOptions o;
  o.explore = ReadExploration(cfg);
  ReadFields(cfg, o, FieldUse::kConfig, FieldPart::kWithoutRunOnly);
  VMPC_CHECK(o.min_object_displacement == 0 || robot.name == "sim", cfg.source(),
             ": collect.min_object_displacement needs the simulator's object poses; use 0 with --robot ", robot.name);
  VMPC_CHECK(o.explore.aim_at_object == 0 || robot.name == "sim", cfg.source(),
             ": explore.aim_at_object needs the simulator's object positions; use 0 with --robot ", robot.name);
  o.config_hash = cfg.Fingerprint();
  ReadFields(cfg, o, FieldUse::kConfig, FieldPart::kRunOnly);
  cfg.CheckAllUsed();
  VMPC_CHECK(robot.name == "sim" || o.workers == 1, "--workers ", o.workers, ": a real robot is one arm; use --workers 1 "
             "with --robot ", robot.name);
  o.out_dir = flags.out;
  data_collection::ParseShard(flags.shard, o.shard_index, o.shard_count);
  o.reflex = robot.reflex;
  o.make_robot = robot.make;
  o.stop = StopFlag();

  o.effective_config = cfg.EffectiveToml();
  VMPC_CHECK(!o.out_dir.empty(), "collect: --out is required");
  // shards of one collection share the directory; any other run excludes them
  const DirLock lock(o.out_dir, "collect",
                     o.shard_count > 1 ? DirLock::Mode::kShared : DirLock::Mode::kExclusive);
  const data_collection::CollectSummary s = data_collection::Collect(o);
  std::cout << "collect: " << flags.out << "\n" << s.Report() << "\n";
  if (s.interrupted) {
    std::cout << "interrupted: rerun the same command to fill in the missing trajectories\n";
    return 130;
  }
  return s.failed > 0 ? 1 : 0;
}

}  // namespace

Runner AddCollect(CLI::App& app) {
  auto flags = std::make_shared<CollectFlags>();
  CLI::App* cmd = app.add_subcommand("collect", "collect random-exploration trajectories on a robot (sim or Sawyer)");
  AddCommonFlags(cmd, flags->common, "configs/collect/sim.toml");
  cmd->add_option("--out", flags->out, "dataset directory (resumable)")->required();
  AddKeyFlag<std::int64_t>(cmd, flags->common, "--trajectories", "collect.trajectories", "number of trajectories");
  AddKeyFlag<int>(cmd, flags->common, "--workers", "collect.workers", "parallel robots; the data do not depend on it");
  AddKeyFlag<std::int64_t>(cmd, flags->common, "--seed", "collect.seed", "collection seed");
  AddKeySwitch(cmd, flags->common, "reflex", "reflex.enabled", "grasp reflex on/off");
  AddKeyFlag<std::string>(cmd, flags->common, "--robot", "collect.robot", "sim (default) or sawyer");
  cmd->add_option("--shard", flags->shard, "write only indices i with i % n == k: --shard k/n")->capture_default_str();
  return [flags] { return RunCollect(*flags); };
}

}  // namespace vmpc::app
