// vmpc make-task: write a task file (goal images and designated points).
#include <cmath>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "deploy_config.h"
#include "points.h"
#include "robot_config.h"
#include "sim_config.h"
#include "vmpc/core/error.h"

namespace vmpc::app {
namespace {

struct MakeTaskFlags {
  CommonFlags common;
  std::optional<std::int64_t> task_seed;
  std::string task_set = "long", out;
  std::vector<std::string> points;
};

/// A real robot: the scene the user arranged is the goal; the goal points are
/// clicked on its frames or given with --point cam:x,y.
int MakeRealTask(robot::Robot& robot, const MakeTaskFlags& f) {
  const robot::Observation obs = robot.Observe();
  const auto points = PointsFromFlagsOrClicks(f.points, robot, obs, "the goal position of the object (d_g)");
  task::Task t;
  for (size_t v = 0; v < obs.cameras.size(); ++v) {
    task::CameraTask c;
    c.name = obs.cameras[v].name;
    c.goal_image = obs.cameras[v].image;
    c.goal_points = {points[v]};
    t.cameras.push_back(std::move(c));
  }
  task::ValidateTask(t, f.out);
  task::WriteTask(f.out, t);
  std::cout << "make-task: " << f.out << ": goal images of " << t.cameras.size() << " cameras from the " << robot.name()
            << "; goal point (" << t.cameras[0].name << ") [" << points[0][0] << ", " << points[0][1]
            << "]; the start points are chosen on the first frame of `vmpc deploy --task " << f.out << "`\n";
  return 0;
}

int RunMakeTask(const MakeTaskFlags& f) {
  ConfigReader cfg = StartCommand(f.common);
  const RobotSetup setup = ReadRobot(cfg, "deploy.robot", StopFlag());
  const double success_px = ReadRunnerOptions(cfg).episode.success_px;  // the rest of the deploy config is checked too, so one file serves both commands
  cfg.CheckAllUsed();
  if (setup.name != "sim") {
    VMPC_CHECK(!f.task_seed.has_value(), "--task-seed generates simulated tasks; on --robot ", setup.name,
               " arrange the goal scene and run make-task without it");
    auto robot = setup.make();
    return MakeRealTask(*robot, f);
  }
  VMPC_CHECK(f.points.empty(), "--point is for real robots; a simulated task takes its points from the scene");
  VMPC_CHECK(f.task_seed.has_value(), "make-task --robot sim needs --task-seed S (and --task-set long|short)");
  auto robot = setup.make();
  const task::Task t = ResolveTask(*robot, "", f.task_seed, f.task_set, success_px);
  task::WriteTask(f.out, t);
  std::cout << "make-task: " << f.out << ": task set " << t.sim.task_set << ", seed " << *f.task_seed << ", object "
            << t.sim.object << " to move " << t.sim.distance() * 100 << " cm, "
            << std::hypot(t.cameras[0].goal_points[0][0] - t.cameras[0].start_points[0][0],
                          t.cameras[0].goal_points[0][1] - t.cameras[0].start_points[0][1])
            << " px in " << t.cameras[0].name << " (success under " << success_px << " px); goal point ("
            << t.cameras[0].name << ") [" << t.cameras[0].goal_points[0][0] << ", " << t.cameras[0].goal_points[0][1]
            << "]\n";
  return 0;
}

}  // namespace

Runner AddMakeTask(CLI::App& app) {
  auto f = std::make_shared<MakeTaskFlags>();
  CLI::App* cmd = app.add_subcommand("make-task", "write a task file (goal images and designated points)");
  AddCommonFlags(cmd, f->common, "configs/deploy/sim.toml");
  AddKeyFlag<std::string>(cmd, f->common, "--robot", "deploy.robot",
                          "sim (default) or sawyer (use --config configs/deploy/sawyer.toml)");
  cmd->add_option("--point", f->points, "real robot: goal point cam:x,y per camera (else clicked on the frames)");
  cmd->add_option("--task-seed", f->task_seed, "seed of the simulated task");
  cmd->add_option("--task-set", f->task_set, "long or short")->capture_default_str();
  cmd->add_option("--out", f->out, "task file to write (images next to it)")->required();
  return [f] { return RunMakeTask(*f); };
}

}  // namespace vmpc::app
