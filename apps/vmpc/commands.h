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
/// Subcommands whose stage has not landed yet: they parse --help and say so.
Runner AddPending(CLI::App& app, const std::string& name, const std::string& description, const std::string& arrives_with);

}  // namespace vmpc::app
