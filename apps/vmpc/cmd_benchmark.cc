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

/// Plots the curves with matplotlib: run without a shell, so that no
/// character of `out` is interpreted.
void Plot(const std::string& out) {
  const std::string script = PlotScript(), python = "/usr/bin/python3";
  if (script.empty() || !std::filesystem::exists(python)) {
    Logger("benchmark")->warn("no plot: tools/plot_benchmark.py (share/vmpc or {}/tools) or {} is missing",
                              VMPC_SOURCE_DIR, python);
    return;
  }
  const std::vector<std::string> argv = {python, script, out + "/episodes.csv", "-o", out + "/curves.png"};
  if (RunProgram(argv) != 0)
    Logger("benchmark")->warn("the plot failed ({} {}); the table is in {}/summary.md", python, script, out);
}

/// Prints the table, plots, and the exit code (130 if interrupted).
int Finish(const std::string& out, const deploy::BenchmarkReport& r) {
  std::cout << "benchmark: " << out << ": " << r.ran << " episodes run, " << r.reused << " reused\n\n"
            << ReadTextFile(out + "/summary.md");
  if (r.interrupted) {
    std::cout << "\ninterrupted: rerun the same command to run the missing episodes\n";
    return 130;
  }
  Plot(out);
  return 0;
}

// the tracker's box against the robot's images, before anything is written
void CheckTracker(const deploy::BenchmarkOptions& o, const robot::Robot& robot) {
  if (std::find(o.costs.begin(), o.costs.end(), "tracker") != o.costs.end())
    deploy::CheckTrackerOptions(o.runner.tracker, robot.image_height(), robot.image_width());
}

/// The real-robot benchmark: every task file with every cost; the operator
/// sets up each start scene, marks the start point(s) where the task has
/// none, and marks where the object ended on the final frame.  Resumable per
/// episode, the same episodes.csv / summary.md as in simulation (task set
/// "real", no cm).
deploy::BenchmarkReport RunRealBenchmark(const deploy::BenchmarkOptions& o, const std::vector<std::string>& files,
                                         robot::Robot& robot, const deploy::Models& models) {
  auto log = Logger("benchmark");
  deploy::BenchmarkReport report;
  for (size_t i = 0; i < files.size(); ++i) {
    const task::Task base = task::ReadTask(files[i]);
    task::CheckTaskMatchesRobot(base, robot.camera_names(), robot.image_height(), robot.image_width(), files[i]);
    const std::string stem = std::filesystem::path(files[i]).stem().string();
    for (const std::string& cost : o.costs) {
      if (o.stop && o.stop->load()) {
        report.interrupted = true;
        break;
      }
      const std::string dir = o.out_dir + "/episodes/" + stem + "/" + cost;
      if (std::filesystem::exists(dir + "/row.csv")) {
        report.rows.push_back(deploy::ReadEpisodesCsv(dir + "/row.csv").at(0));
        ++report.reused;
        continue;
      }
      std::printf("\n=== task %s (%zu/%zu), cost %s: set up the start scene, then press Enter ", stem.c_str(), i + 1,
                  files.size(), cost.c_str());
      std::fflush(stdout);
      std::string line;
      VMPC_CHECK(static_cast<bool>(std::getline(std::cin, line)), "no answer on stdin (the benchmark asks the operator "
                 "to set up every start scene); rerun to continue where it stopped");
      task::Task t = base;
      const robot::Observation first = robot.Observe();
      if (!t.has_start()) {
        const auto pts = AskPoints(robot, first, "the object to move (d_0)", std::cin);
        for (size_t v = 0; v < pts.size(); ++v) t.cameras[v].start_points = {pts[v]};
      }
      MakeDirs(dir);
      const deploy::EpisodeResult r = deploy::RunTaskEpisode(robot, models, cost, t, o.runner, dir);
      if (r.end == deploy::EpisodeEnd::kInterrupted) {
        report.interrupted = true;
        break;
      }
      std::printf("episode ended (%s); the final frame is %s/frames/final.png\n", r.EndName().c_str(), dir.c_str());
      const auto final_pts = AskPoints(robot, robot.Observe(), "where the object is now", std::cin);
      deploy::EpisodeRow row;
      row.task_set = "real";
      row.task = static_cast<int>(i);
      row.cost = cost;
      const task::Point& g = t.cameras[0].goal_points[0];
      row.start_px = std::hypot(t.cameras[0].start_points[0][0] - g[0], t.cameras[0].start_points[0][1] - g[1]);
      row.final_px = std::hypot(final_pts[0][0] - g[0], final_pts[0][1] - g[1]);
      row.start_cm = row.final_cm = -1;
      row.success = row.final_px < o.runner.episode.success_px;
      row.steps = r.steps;
      row.plan_s = r.plan_seconds_mean;
      row.end = r.EndName();
      deploy::WriteEpisodesCsv(dir + "/row.csv", {row});
      report.rows.push_back(row);
      ++report.ran;
      log->info("task {} cost {}: final distance {:.1f} px (operator), {}", stem, cost, row.final_px,
                row.success ? "success" : "failure");
    }
    if (report.interrupted) break;
  }
  deploy::WriteEpisodesCsv(o.out_dir + "/episodes.csv", report.rows);
  WriteTextFile(o.out_dir + "/summary.md", deploy::SummaryMarkdown(report.rows, o.runner.episode.success_px));
  return report;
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
  for (const auto& c : o.costs) deploy::CheckCostName(c);
  bool needs_registration = false;
  for (const auto& c : o.costs) needs_registration = needs_registration || c == "registration";
  VMPC_CHECK(!needs_registration || !f.registration.empty(),
             "the registration cost needs --registration runs/NAME (or leave it out with --costs)");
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
    for (const auto& c : o.costs)
      VMPC_CHECK(c != "oracle", "--costs: oracle needs the simulator's true positions; leave it out on --robot ",
                 setup.name);
    auto robot = o.make_robot();
    CheckTracker(o, *robot);
    const deploy::Models models = o.load_models(*robot);
    const DirLock lock(f.out, "benchmark");
    WriteTextFile(f.out + "/config.toml", cfg.EffectiveToml());
    return Finish(f.out, RunRealBenchmark(o, task_files, *robot, models));
  }
  {
    // refuse mismatched models before the first episode, not in a worker
    auto robot = o.make_robot();
    CheckTracker(o, *robot);
    o.load_models(*robot);
  }
  const DirLock lock(f.out, "benchmark");
  WriteTextFile(f.out + "/config.toml", cfg.EffectiveToml());
  return Finish(f.out, deploy::RunBenchmark(o));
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
