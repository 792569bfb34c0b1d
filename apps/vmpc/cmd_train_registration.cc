// vmpc train-registration: the self-supervised registration network.
#include "commands.h"
#include "vmpc/core/error.h"
#include "train_config.h"
#include "vmpc/training/registration_trainer.h"

namespace vmpc::app {
namespace {

int RunTrainRegistration(const TrainFlags& flags) {
  ConfigReader cfg = StartCommand(flags.common);
  registration::RegistrationNetOptions m;
  ReadFields(cfg, m);
  training::RegistrationTrainOptions o;
  ReadFields(cfg, o);
  VMPC_CHECK(o.smoothness_edge_weight >= 0, cfg.source(), ": train.smoothness_edge_weight must be >= 0 (0 = the paper's "
             "plain smoothness), got ", o.smoothness_edge_weight);
  VMPC_CHECK(o.photometric == "charbonnier" || o.photometric == "census", cfg.source(), ": train.photometric '",
             o.photometric, "' is not a data term; valid values are: charbonnier, census");
  training::TrainLoopOptions loop = ReadLoopOptions(cfg, flags);
  const torch::Device device = training::ParseDevice(loop.device);
  const distributed::DistributedOptions dist = ReadDistributedOptions(cfg);
  cfg.CheckAllUsed();
  registration::CheckOptions(m, cfg.source());

  const auto data = ParseDataFlags(flags.data);
  training::RegistrationTask task(m, o, data, device);
  return RunTrainTask(task, loop, cfg, data, dist);
}

}  // namespace

Runner AddTrainRegistration(CLI::App& app) {
  auto flags = std::make_shared<TrainFlags>();
  CLI::App* cmd = app.add_subcommand("train-registration", "train the self-supervised registration network");
  AddTrainFlags(cmd, *flags, "configs/train/registration_small.toml");
  return [flags] { return RunTrainRegistration(*flags); };
}

}  // namespace vmpc::app
