// vmpc make-task: write a task file (goal images and designated points).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "deploy_config.h"
#include "sim_config.h"
#include "vmpc/core/error.h"

namespace vmpc::app {
namespace {

struct MakeTaskFlags {
  CommonFlags common;
  std::optional<std::string> robot;
  std::optional<std::int64_t> task_seed;
  std::string task_set = "long", out;
};

int RunMakeTask(const MakeTaskFlags& f) {
  ConfigReader cfg = StartCommand(f.common);
  OverrideIf(cfg, "deploy.robot", f.robot);
  ReadRobotName(cfg, "deploy.robot");
  const sim::SimRobotOptions sim_options = ReadSimRobotOptions(cfg);
  ReadRunnerOptions(cfg);  // the rest of the deploy config is checked too, so one file serves both commands
  cfg.Get<std::string>("deploy.device", "cpu");
  cfg.CheckAllUsed();
  VMPC_CHECK(f.task_seed.has_value(), "make-task --robot sim needs --task-seed S (and --task-set long|short)");
  auto robot = sim::MakeSimRobot(sim_options);
  const task::Task t = ResolveTask(*robot, "", f.task_seed, f.task_set);
  task::WriteTask(f.out, t);
  std::cout << "make-task: " << f.out << ": task set " << t.sim.task_set << ", seed " << *f.task_seed << ", object "
            << t.sim.object << " to move " << t.sim.distance() * 100 << " cm; goal point (front) ["
            << t.cameras[0].goal_points[0][0] << ", " << t.cameras[0].goal_points[0][1] << "]\n";
  return 0;
}

}  // namespace

Runner AddMakeTask(CLI::App& app) {
  auto f = std::make_shared<MakeTaskFlags>();
  CLI::App* cmd = app.add_subcommand("make-task", "write a task file (goal images and designated points)");
  AddCommonFlags(cmd, f->common, "configs/deploy/sim.toml");
  cmd->add_option("--robot", f->robot, "sim (default); tasks on the Sawyer come with its backend");
  cmd->add_option("--task-seed", f->task_seed, "seed of the simulated task");
  cmd->add_option("--task-set", f->task_set, "long or short")->capture_default_str();
  cmd->add_option("--out", f->out, "task file to write (images next to it)")->required();
  return [f] { return RunMakeTask(*f); };
}

}  // namespace vmpc::app
