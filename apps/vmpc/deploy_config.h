#pragma once
// Config keys and flags shared by make-task, deploy and benchmark.
#include <optional>
#include <string>

#include "vmpc/config/config_reader.h"
#include "vmpc/deploy/runner.h"
#include "vmpc/task/task.h"

namespace vmpc::app {

/// Keys under [deploy] (steps, replan_every_step, success_px,
/// early_stop_steps, plan_previews, write_frames, seed), [cem], [cost],
/// [tracker] and [registration].
deploy::RunnerOptions ReadRunnerOptions(ConfigReader& cfg);

/// --task FILE, or --task-seed S with --task-set NAME (simulation).
/// @throws vmpc::Error when both or neither are given.
task::Task ResolveTask(robot::Robot& robot, const std::string& task_file, const std::optional<std::int64_t>& seed,
                       const std::string& task_set);

}  // namespace vmpc::app
