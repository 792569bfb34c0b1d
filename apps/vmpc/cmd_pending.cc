#include <iostream>

#include "commands.h"

namespace vmpc::app {

Runner AddPending(CLI::App& app, const std::string& name, const std::string& description,
                  const std::string& arrives_with) {
  CLI::App* cmd = app.add_subcommand(name, description + " [not built yet]");
  cmd->allow_extras();
  return [name, arrives_with] {
    std::cerr << "vmpc " << name << ": not built yet; it arrives with " << arrives_with << ".\n";
    return 2;
  };
}

}  // namespace vmpc::app
