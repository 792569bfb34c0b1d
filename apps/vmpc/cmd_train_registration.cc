// vmpc train-registration: the self-supervised registration network.
#include "commands.h"
#include "vmpc/core/error.h"
#include "train_config.h"
#include "vmpc/training/registration_trainer.h"

namespace vmpc::app {
namespace {

int RunTrainRegistration(const TrainFlags& flags) {
  ConfigReader cfg = StartCommand(flags.common);
  OverrideIf(cfg, "train.steps", flags.steps);
  OverrideIf(cfg, "train.device", flags.device);
  registration::RegistrationNetOptions m;
  m.down_widths(cfg.Get<std::vector<std::int64_t>>("model.down_widths", m.down_widths()));
  m.up_widths(cfg.Get<std::vector<std::int64_t>>("model.up_widths", m.up_widths()));
  m.kernel_size(cfg.Get<std::int64_t>("model.kernel_size", m.kernel_size()));
  m.skip_connections(cfg.Get<bool>("model.skip_connections", m.skip_connections()));
  training::RegistrationTrainOptions o;
  o.batch_size = cfg.Get("train.batch_size", o.batch_size);
  o.learning_rate = cfg.Get("train.learning_rate", o.learning_rate);
  o.lr_decay_steps = cfg.Get<std::vector<std::int64_t>>("train.lr_decay_steps", o.lr_decay_steps);
  o.lr_decay_factor = cfg.Get("train.lr_decay_factor", o.lr_decay_factor);
  o.smoothness_weight = cfg.Get("train.smoothness_weight", o.smoothness_weight);
  o.smoothness_edge_weight = cfg.Get("train.smoothness_edge_weight", o.smoothness_edge_weight);
  VMPC_CHECK(o.smoothness_edge_weight >= 0, cfg.source(), ": train.smoothness_edge_weight must be >= 0 (0 = the paper's "
             "plain smoothness), got ", o.smoothness_edge_weight);
  o.photometric = cfg.Get<std::string>("train.photometric", o.photometric);
  VMPC_CHECK(o.photometric == "charbonnier" || o.photometric == "census", cfg.source(), ": train.photometric '",
             o.photometric, "' is not a data term; valid values are: charbonnier, census");
  o.census_radius = cfg.Get("train.census_radius", o.census_radius);
  o.photometric_levels = cfg.Get("train.photometric_levels", o.photometric_levels);
  o.forward_backward = cfg.Get("train.forward_backward", o.forward_backward);
  o.forward_backward_weight = cfg.Get("train.forward_backward_weight", o.forward_backward_weight);
  o.curriculum.h_start = cfg.Get("curriculum.h_start", o.curriculum.h_start);
  o.curriculum.h_cap = cfg.Get("curriculum.h_max", o.curriculum.h_cap);
  o.curriculum.ramp_steps = cfg.Get<std::int64_t>("curriculum.ramp_steps", o.curriculum.ramp_steps);
  o.pair_sampling = cfg.Get<std::string>("train.pair_sampling", o.pair_sampling);
  o.object_motion_share = cfg.Get("train.object_motion_share", o.object_motion_share);
  o.init_from = cfg.Get<std::string>("train.init_from", o.init_from);
  o.window = cfg.Get("train.window", o.window);
  o.seed = static_cast<std::uint64_t>(cfg.Get<std::int64_t>("train.seed", 0));
  o.loader_threads = cfg.Get("train.loader_threads", o.loader_threads);
  o.validation_fraction = cfg.Get("train.validation_fraction", o.validation_fraction);
  o.val_batches = cfg.Get("train.val_batches", o.val_batches);
  const torch::Device device = training::ParseDevice(cfg.Get<std::string>("train.device", "cpu"));
  training::TrainLoopOptions loop = ReadLoopOptions(cfg, flags);
  const distributed::DistributedOptions dist = ReadDistributedOptions(cfg);
  cfg.CheckAllUsed();
  registration::CheckOptions(m, cfg.source());

  training::RegistrationTask task(m, o, ParseDataFlags(flags.data), device);
  return RunTrainTask(task, loop, cfg, dist);
}

}  // namespace

Runner AddTrainRegistration(CLI::App& app) {
  auto flags = std::make_shared<TrainFlags>();
  CLI::App* cmd = app.add_subcommand("train-registration", "train the self-supervised registration network");
  AddTrainFlags(cmd, *flags, "configs/train/registration_small.toml");
  return [flags] { return RunTrainRegistration(*flags); };
}

}  // namespace vmpc::app
