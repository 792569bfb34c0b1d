// vmpc benchmark: the seeded pushing benchmark in simulation, every cost side by side (SPEC 9).
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "deploy_config.h"
#include "sim_config.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/log.h"
#include "vmpc/deploy/benchmark.h"
#include "vmpc/training/train_loop.h"

namespace vmpc::app {
namespace {

struct BenchmarkFlags {
  CommonFlags common;
  std::string predictor, registration, out;
  std::optional<std::string> costs, device;
  std::optional<int> tasks, workers, steps;
};

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

/// Runs tools/plot_benchmark.py (matplotlib) if this is a source checkout.
void Plot(const std::string& out) {
  const std::string script = std::string(VMPC_SOURCE_DIR) + "/tools/plot_benchmark.py";
  if (!std::filesystem::exists(script) || !std::filesystem::exists("/usr/bin/python3")) {
    Logger("benchmark")->warn("no plot: {} or /usr/bin/python3 is missing", script);
    return;
  }
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + out + "/episodes.csv' -o '" + out + "/curves.png'";
  if (std::system(cmd.c_str()) != 0)
    Logger("benchmark")->warn("the plot failed ({}); the table is in {}/summary.md", cmd, out);
}

int RunBenchmarkCommand(const BenchmarkFlags& f) {
  ConfigReader cfg = StartCommand(f.common);
  if (f.costs) {
    std::string list = "[";
    for (const auto& c : SplitList(*f.costs)) list += (list.size() > 1 ? ", \"" : "\"") + c + "\"";
    cfg.Override("benchmark.costs=" + list + "]");
  }
  OverrideIf(cfg, "benchmark.tasks_per_set", f.tasks);
  OverrideIf(cfg, "benchmark.workers", f.workers);
  OverrideIf(cfg, "deploy.steps", f.steps);
  OverrideIf(cfg, "deploy.device", f.device);
  ReadRobotName(cfg, "deploy.robot");
  deploy::BenchmarkOptions o;
  o.task_sets = cfg.Get("benchmark.task_sets", o.task_sets);
  o.tasks_per_set = cfg.Get("benchmark.tasks_per_set", o.tasks_per_set);
  o.seed = static_cast<std::uint64_t>(cfg.Get<std::int64_t>("benchmark.seed", 0));
  o.costs = cfg.Get("benchmark.costs", o.costs);
  o.workers = cfg.Get("benchmark.workers", o.workers);
  const torch::Device device = training::ParseDevice(cfg.Get<std::string>("deploy.device", "cpu"));
  const sim::SimRobotOptions sim_options = ReadSimRobotOptions(cfg);
  o.runner = ReadRunnerOptions(cfg);
  cfg.CheckAllUsed();
  for (const auto& c : o.costs) deploy::CheckCostName(c);
  bool needs_registration = false;
  for (const auto& c : o.costs) needs_registration = needs_registration || c == "registration";
  VMPC_CHECK(!needs_registration || !f.registration.empty(),
             "the registration cost needs --registration runs/NAME (or leave it out with --costs)");
  o.out_dir = f.out;
  o.make_robot = [sim_options] { return sim::MakeSimRobot(sim_options); };
  const std::string pred = f.predictor, reg = needs_registration ? f.registration : "";
  o.load_models = [pred, reg, device](robot::Robot& robot) { return deploy::LoadModels(pred, reg, device, robot); };
  o.stop = StopFlag();
  {
    // refuse mismatched models before the first episode, not in a worker
    auto robot = o.make_robot();
    o.load_models(*robot);
  }
  MakeDirs(f.out);
  WriteTextFile(f.out + "/config.toml", cfg.EffectiveToml());
  const deploy::BenchmarkReport r = deploy::RunBenchmark(o);
  std::cout << "benchmark: " << f.out << ": " << r.ran << " episodes run, " << r.reused << " reused\n\n"
            << ReadTextFile(f.out + "/summary.md");
  if (r.interrupted) {
    std::cout << "\ninterrupted: rerun the same command to run the missing episodes\n";
    return 130;
  }
  Plot(f.out);
  return 0;
}

}  // namespace

Runner AddBenchmark(CLI::App& app) {
  auto f = std::make_shared<BenchmarkFlags>();
  CLI::App* cmd = app.add_subcommand("benchmark", "run the seeded pushing benchmark with every cost (simulation)");
  AddCommonFlags(cmd, f->common, "configs/benchmark/sim_push.toml");
  cmd->add_option("--predictor", f->predictor, "predictor run folder")->required();
  cmd->add_option("--registration", f->registration, "registration run folder (for the registration cost)");
  cmd->add_option("--out", f->out, "benchmark folder (resumable)")->required();
  cmd->add_option("--costs", f->costs, "comma-separated: registration,propagation,tracker,oracle (benchmark.costs)");
  cmd->add_option("--tasks", f->tasks, "tasks per task set (benchmark.tasks_per_set)");
  cmd->add_option("--workers", f->workers, "episodes in parallel (benchmark.workers); results do not depend on it");
  cmd->add_option("--steps", f->steps, "real steps per episode (deploy.steps)");
  cmd->add_option("--device", f->device, "cpu or cuda (deploy.device)");
  return [f] { return RunBenchmarkCommand(*f); };
}

}  // namespace vmpc::app
