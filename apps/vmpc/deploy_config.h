#pragma once
// Config keys and flags shared by make-task, deploy and benchmark.
#include <optional>
#include <string>

#include "cli.h"
#include "robot_config.h"
#include "vmpc/config/config_reader.h"
#include "vmpc/deploy/runner.h"
#include "vmpc/task/task.h"

namespace vmpc::app {

/// Keys under [deploy] (steps, replan_every_step, success_px,
/// early_stop_steps, plan_previews, write_frames, seed, device), [cem],
/// [cost], [tracker], [registration] and [sim_predictor].
deploy::RunnerOptions ReadRunnerOptions(ConfigReader& cfg);

/// `--predictor DIR` (a learned run folder) or `--predictor sim` (the
/// simulator as the model, deploy::SimPredictor on `sim_workers` threads), and
/// `registration_dir` unless empty.  @throws vmpc::Error naming the flag: sim
/// with a robot that is not simulated, or a run folder that does not fit.
deploy::Models LoadModelsFor(const std::string& predictor, const std::string& registration_dir, c10::Device device,
                             const robot::Robot& robot, int sim_workers);
/// The robot's scene (`config_source`'s [sim]) against the one each model's
/// training data were collected in (the run folders' scene.toml), before
/// anything runs.  @throws vmpc::Error naming the first key that differs.
void CheckModelsScene(const RobotSetup& setup, const std::string& config_source, const std::string& predictor,
                      const std::string& registration_dir);
/// The flags deploy and benchmark share: --predictor (required), --registration,
/// --device and --steps (deploy.device, deploy.steps).
void AddModelFlags(CLI::App* cmd, CommonFlags& common, std::string& predictor, std::string& registration);
/// True for `--predictor sim`.
bool IsSimPredictor(const std::string& predictor);

/// --task FILE, or --task-seed S with --task-set NAME (simulation; the task
/// starts at least task::kStartBeyondSuccess × success_px from its goal).
/// @throws vmpc::Error when both or neither are given.
task::Task ResolveTask(robot::Robot& robot, const std::string& task_file, const std::optional<std::int64_t>& seed,
                       const std::string& task_set, double success_px);

}  // namespace vmpc::app
