// vmpc deploy: one episode of visual MPC with retrying on a robot (docs/design.md sections 6-8).
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "deploy_config.h"
#include "points.h"
#include "robot_config.h"
#include "sim_config.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/training/train_loop.h"

namespace vmpc::app {
namespace {


struct DeployFlags {
  CommonFlags common;
  std::string predictor, registration, cost, task, task_set = "long", out;
  std::optional<std::int64_t> task_seed;
  std::vector<std::string> points;
  bool dry_run = false;
};

int RunDeploy(const DeployFlags& f) {
  ConfigReader cfg = StartCommand(f.common);
  const deploy::Cost cost = deploy::ParseCost(f.cost);
  const deploy::CostInfo& info = deploy::InfoOf(cost);
  const RobotSetup setup = ReadRobot(cfg, "deploy.robot", StopFlag());
  const deploy::RunnerOptions options = [&] {
    deploy::RunnerOptions o = ReadRunnerOptions(cfg);
    o.episode.stop = StopFlag();
    o.episode.dry_run = f.dry_run;
    return o;
  }();
  const torch::Device device = training::ParseDevice(options.device);
  const int sim_workers = options.sim_predictor_workers;
  cfg.CheckAllUsed();
  CheckModelsScene(setup, cfg.source(), f.predictor, info.needs_registration ? f.registration : "");
  VMPC_CHECK(!info.needs_registration || !f.registration.empty(), "--cost ", info.name,
             " needs --registration runs/NAME (a run folder of `vmpc train-registration`)");

  VMPC_CHECK(setup.name == "sim" || !f.task.empty(), "--robot ", setup.name, " needs --task FILE (make one with "
             "`vmpc make-task --robot ", setup.name, " --out task.toml`); --task-seed generates simulated tasks only");
  auto robot = setup.make();
  task::Task task = ResolveTask(*robot, f.task, f.task_seed, f.task_set, options.episode.success_px);
  const std::string task_source = f.task.empty() ? "the generated task" : f.task;
  deploy::CheckTaskForRobot(task, *robot, task_source);
  // d_0 from --point, or (a real robot, whose first frame becomes I_0) clicked on that frame
  if (!f.points.empty() || (robot->privileged() == nullptr && !task.has_start())) {
    const auto pts = PointsFromFlagsOrClicks(f.points, *robot, robot->Observe(), "the object to move (d_0)");
    for (size_t v = 0; v < pts.size(); ++v) task.cameras[v].start_points = {pts[v]};
  }
  task::ValidateTask(task, task_source);
  if (info.needs_tracker) deploy::CheckTrackerOptions(options.tracker, robot->image_height(), robot->image_width());
  // a model that does not fit is refused before anything is written
  const deploy::Models models =
      LoadModelsFor(f.predictor, info.needs_registration ? f.registration : "", device, *robot, sim_workers);
  if (IsSimPredictor(f.predictor) && cost == deploy::Cost::kPropagation)
    std::printf("deploy: --predictor sim: the propagation cost is then the exact propagation (the simulator carries "
                "the distribution)\n");
  const DirLock lock(f.out, "deploy");
  WriteTextFile(f.out + "/config.toml", cfg.EffectiveToml());
  const deploy::EpisodeResult r = deploy::RunTaskEpisode(*robot, models, cost, task, options, f.out);
  std::printf("deploy: %s: cost %s, %d steps (%s), final distance %.1f px%s, %s; %.2f s per replan (%d replans)\n",
              f.out.c_str(), f.cost.c_str(), r.steps, r.EndName().c_str(), r.final_px[0],
              r.final_cm >= 0 ? (" / " + std::to_string(r.final_cm).substr(0, 5) + " cm").c_str() : "",
              r.success ? "success" : "not at the goal", r.plan_seconds_mean, r.replans);
  if (f.dry_run) std::printf("dry run: the plan is in %s/plan.csv and %s/plans/000.png; the arm did not move\n",
                             f.out.c_str(), f.out.c_str());
  return r.end == deploy::EpisodeEnd::kInterrupted ? 130 : 0;
}

}  // namespace

Runner AddDeploy(CLI::App& app) {
  auto f = std::make_shared<DeployFlags>();
  CLI::App* cmd = app.add_subcommand("deploy", "run one episode of visual MPC with retrying on a robot");
  AddCommonFlags(cmd, f->common, "configs/deploy/sim.toml");
  AddModelFlags(cmd, f->common, f->predictor, f->registration);
  cmd->add_option("--cost", f->cost, "registration (ours), propagation, tracker, oracle (sim) or do-nothing (sim: zero actions, the baseline)")->required();
  cmd->add_option("--task", f->task, "task file (vmpc make-task)");
  cmd->add_option("--task-seed", f->task_seed, "generate a simulated task from this seed instead");
  cmd->add_option("--task-set", f->task_set, "long or short, with --task-seed")->capture_default_str();
  cmd->add_option("--point", f->points, "designated point cam:x,y (or x,y in camera order) in the first frame, one "
                  "per camera (overrides d_0; a real robot without them asks for clicks)");
  cmd->add_flag("--dry-run", f->dry_run, "plan once from the first frame and write the plan; never move the arm");
  cmd->add_option("--out", f->out, "episode folder")->required();
  AddKeyFlag<std::string>(cmd, f->common, "--robot", "deploy.robot", "sim (default) or sawyer");
  AddKeyFlag<std::int64_t>(cmd, f->common, "--seed", "deploy.seed", "planner seed");
  return [f] { return RunDeploy(*f); };
}

}  // namespace vmpc::app
