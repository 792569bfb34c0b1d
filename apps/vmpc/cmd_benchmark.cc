// vmpc benchmark: the seeded pushing benchmark in simulation, every cost side by side (docs/design.md section 9).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "deploy_config.h"
#include "points.h"
#include "robot_config.h"
#include "sim_config.h"
#include "vmpc/config/fields.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/log.h"
#include "vmpc/core/process.h"
#include "vmpc/deploy/benchmark.h"
#include "vmpc/training/train_loop.h"

namespace vmpc::app {
namespace {

struct BenchmarkFlags {
  CommonFlags common;
  std::string predictor, registration, out;
  std::optional<std::string> costs;
  std::vector<std::string> tasks;  ///< a count (sim) or task files (a real robot)
};

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

/// tools/plot_benchmark.py: installed beside the binary (share/vmpc), else
/// in the source tree this binary was built from; "" if neither exists.
std::string PlotScript() {
  const std::string installed = ExecutableDir() + "/../share/vmpc/plot_benchmark.py";
  if (std::filesystem::exists(installed)) return installed;
  const std::string source = std::string(VMPC_SOURCE_DIR) + "/tools/plot_benchmark.py";
  return std::filesystem::exists(source) ? source : std::string();
}

/// Plots the curves with matplotlib, the success line at the config's
/// `success_px`: run without a shell, so that no character of `out` is interpreted.
void Plot(const std::string& out, double success_px) {
  const std::string script = PlotScript(), python = "/usr/bin/python3";
  if (script.empty() || !std::filesystem::exists(python)) {
    Logger("benchmark")->warn("no plot: tools/plot_benchmark.py (share/vmpc or {}/tools) or {} is missing",
                              VMPC_SOURCE_DIR, python);
    return;
  }
  std::ostringstream px;
  px.precision(17);
  px << success_px;
  const std::vector<std::string> argv = {python, script, out + "/episodes.csv", "-o", out + "/curves.png",
                                         "--success-px", px.str()};
  if (RunProgram(argv) != 0)
    Logger("benchmark")->warn("the plot failed ({} {}); the table is in {}/summary.md", python, script, out);
}

/// Prints the table, plots, and the exit code (130 if interrupted).
int Finish(const std::string& out, const deploy::BenchmarkReport& r, double success_px) {
  std::cout << "benchmark: " << out << ": " << r.ran << " episodes run, " << r.reused << " reused\n\n"
            << ReadTextFile(out + "/summary.md");
  if (r.interrupted) {
    std::cout << "\ninterrupted: rerun the same command to run the missing episodes\n";
    return 130;
  }
  Plot(out, success_px);
  return 0;
}

// the tracker's box against the robot's images, before anything is written
void CheckTracker(const deploy::BenchmarkOptions& o, const robot::Robot& robot) {
  for (const deploy::Cost c : deploy::ParseCosts(o.costs))
    if (deploy::InfoOf(c).needs_tracker)
      deploy::CheckTrackerOptions(o.runner.tracker, robot.image_height(), robot.image_width());
}

int RunBenchmarkCommand(const BenchmarkFlags& f) {
  ConfigReader cfg = StartCommand(f.common);
  if (f.costs) {
    std::string list = "[";
    for (const auto& c : SplitList(*f.costs)) list += (list.size() > 1 ? ", \"" : "\"") + c + "\"";
    cfg.Override("benchmark.costs=" + list + "]");
  }
  std::vector<std::string> task_files;
  if (f.tasks.size() == 1 && f.tasks[0].find_first_not_of("0123456789") == std::string::npos) {
    cfg.Override("benchmark.tasks_per_set=" + f.tasks[0]);
  } else {
    task_files = f.tasks;
  }
  const RobotSetup setup = ReadRobot(cfg, "deploy.robot", StopFlag());
  VMPC_CHECK(setup.name == "sim" || !task_files.empty(), "--robot ", setup.name, " needs --tasks FILE... (task files "
             "of `vmpc make-task --robot ", setup.name, "`)");
  VMPC_CHECK(setup.name != "sim" || task_files.empty(), "--tasks '", f.tasks.empty() ? "" : f.tasks[0], "': in "
             "simulation --tasks is the number of seeded tasks per task set; task files are for a real robot");
  deploy::BenchmarkOptions o;
  ReadFields(cfg, o);
  o.runner = ReadRunnerOptions(cfg);
  const torch::Device device = training::ParseDevice(o.runner.device);
  const int sim_workers = o.runner.sim_predictor_workers;
  cfg.CheckAllUsed();
  bool needs_registration = false;
  for (const deploy::Cost c : deploy::ParseCosts(o.costs))
    needs_registration = needs_registration || deploy::InfoOf(c).needs_registration;
  VMPC_CHECK(!needs_registration || !f.registration.empty(),
             "the registration cost needs --registration runs/NAME (or leave it out with --costs)");
  CheckModelsScene(setup, cfg.source(), f.predictor, needs_registration ? f.registration : "");
  o.out_dir = f.out;
  o.make_robot = setup.make;
  const std::string pred = f.predictor, reg = needs_registration ? f.registration : "";
  o.load_models = [pred, reg, device, sim_workers](robot::Robot& robot) {
    return LoadModelsFor(pred, reg, device, robot, sim_workers);
  };
  if (IsSimPredictor(pred))
    std::printf("benchmark: --predictor sim: the simulator is the model (the upper bound); the propagation cost is "
                "then the exact propagation\n");
  o.stop = StopFlag();
  o.runner.episode.stop = StopFlag();
  if (setup.name != "sim") {
    deploy::CheckCostsForRealRobot(o.costs);  // before the robot is connected
    auto robot = o.make_robot();
    CheckTracker(o, *robot);
    const deploy::Models models = o.load_models(*robot);
    const DirLock lock(f.out, "benchmark");
    WriteTextFile(f.out + "/config.toml", cfg.EffectiveToml());
    deploy::BenchmarkOperator op;
    op.wait_for_scene = [] {
      std::string line;
      VMPC_CHECK(static_cast<bool>(std::getline(std::cin, line)), "no answer on stdin (the benchmark asks the operator "
                 "to set up every start scene); rerun to continue where it stopped");
    };
    op.mark = [&robot = *robot](const robot::Observation& frame, const std::string& what) {
      return AskPoints(robot, frame, what, std::cin);
    };
    return Finish(f.out, deploy::RunRealBenchmark(o, task_files, *robot, models, op), o.runner.episode.success_px);
  }
  {
    // refuse mismatched models before the first episode, not in a worker
    auto robot = o.make_robot();
    CheckTracker(o, *robot);
    o.load_models(*robot);
  }
  const DirLock lock(f.out, "benchmark");
  WriteTextFile(f.out + "/config.toml", cfg.EffectiveToml());
  return Finish(f.out, deploy::RunBenchmark(o), o.runner.episode.success_px);
}

}  // namespace

Runner AddBenchmark(CLI::App& app) {
  auto f = std::make_shared<BenchmarkFlags>();
  CLI::App* cmd = app.add_subcommand("benchmark", "run the pushing benchmark with every cost (seeded sim tasks, or task files on a real robot)");
  AddCommonFlags(cmd, f->common, "configs/benchmark/sim_push.toml");
  AddModelFlags(cmd, f->common, f->predictor, f->registration);
  cmd->add_option("--out", f->out, "benchmark folder (resumable)")->required();
  cmd->add_option("--costs", f->costs, "comma-separated: registration,propagation,tracker,oracle (benchmark.costs)");
  cmd->add_option("--tasks", f->tasks, "sim: tasks per task set (benchmark.tasks_per_set); a real robot: task files");
  AddKeyFlag<int>(cmd, f->common, "--workers", "benchmark.workers", "episodes in parallel; results do not depend on it");
  return [f] { return RunBenchmarkCommand(*f); };
}

}  // namespace vmpc::app
