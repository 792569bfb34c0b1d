#pragma once
// The subcommands of `vmpc`, each defined in cmd_<name>.cc.  Add registers
// the subcommand's flags; the callback runs it and returns the exit code.
#include <functional>

#include <CLI/CLI.hpp>

namespace vmpc::app {

using Runner = std::function<int()>;

Runner AddSynth(CLI::App& app);
Runner AddCollect(CLI::App& app);
Runner AddTrainPredictor(CLI::App& app);
Runner AddTrainRegistration(CLI::App& app);
Runner AddInspect(CLI::App& app);
Runner AddMakeTask(CLI::App& app);
Runner AddDeploy(CLI::App& app);
Runner AddBenchmark(CLI::App& app);
Runner AddPreview(CLI::App& app);

}  // namespace vmpc::app
