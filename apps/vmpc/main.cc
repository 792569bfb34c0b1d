// vmpc: visual model-predictive control with registration-based retrying.
#include <iostream>
#include <map>

#include <CLI/CLI.hpp>

#include "cli.h"
#include "commands.h"
#include "vmpc/core/error.h"

int main(int argc, char** argv) {
  using namespace vmpc::app;
  CLI::App app{"vmpc: a robot arm that teaches itself to push objects from camera images "
               "(visual MPC with registration-based retrying, Ebert et al. CoRL 2018)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", ProgramVersion());
  app.failure_message(  // before the subcommands, which copy it
      [](const CLI::App* a, const CLI::Error& e) { return CutLongLines(CLI::FailureMessage::simple(a, e)); });

  std::map<std::string, Runner> runners;
  runners["collect"] = AddCollect(app);
  runners["train-predictor"] = AddTrainPredictor(app);
  runners["train-registration"] = AddTrainRegistration(app);
  runners["make-task"] = AddMakeTask(app);
  runners["deploy"] = AddDeploy(app);
  runners["benchmark"] = AddBenchmark(app);
  runners["preview"] = AddPreview(app);
  runners["inspect"] = AddInspect(app);
  runners["synth"] = AddSynth(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); a bad command line exits 1, as every other error
    return app.exit(e) == 0 ? 0 : 1;
  }
  try {
    for (CLI::App* sub : app.get_subcommands()) return runners.at(sub->get_name())();
  } catch (const vmpc::Error& e) {
    std::cerr << "vmpc: error: " << CutLongLines(e.what()) << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "vmpc: internal error: " << CutLongLines(e.what()) << "\n";
    return 3;
  }
  return 0;
}
