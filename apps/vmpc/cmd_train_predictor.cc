// vmpc train-predictor: the action-conditioned video predictor.
#include "commands.h"
#include "train_config.h"
#include "vmpc/core/error.h"
#include "vmpc/dataset/index.h"

namespace vmpc::app {
namespace {

int RunTrainPredictor(const TrainFlags& flags) {
  ConfigReader cfg = StartCommand(flags.common);
  const auto data = ParseDataFlags(flags.data);
  // the model is shaped by the data: cameras and image size come from it
  const auto first = dataset::IndexDataset(data.front().dir);
  VMPC_CHECK(!first.trajectories.empty(), data.front().dir, ": no valid trajectories");
  const auto& dims = first.trajectories.front().dims;
  predictor::VideoPredictorOptions m(dims.C, dims.H, dims.W);
  ReadFields(cfg, m);
  training::PredictorTrainOptions o;
  ReadFields(cfg, o);
  VMPC_CHECK(o.strip_samples >= 0 && o.strip_sequences >= 1, cfg.source(),
             ": train.strip_samples must be >= 0 and train.strip_sequences >= 1, got ", o.strip_samples, " and ",
             o.strip_sequences);
  training::TrainLoopOptions loop = ReadLoopOptions(cfg, flags);
  const torch::Device device = training::ParseDevice(loop.device);
  const distributed::DistributedOptions dist = ReadDistributedOptions(cfg);
  cfg.CheckAllUsed();
  predictor::CheckOptions(m, cfg.source());
  VMPC_CHECK(o.gan_weight == 0 || dist.world_size <= 1, cfg.source(), ": train.gan_weight > 0 is not supported with "
             "data-parallel training yet; train in one process (world size ", dist.world_size, ")");

  training::PredictorTask task(m, o, data, device);
  return RunTrainTask(task, loop, cfg, dist, [&task] {
    const auto [model_l1, copy_l1] = task.ValidationL1();
    return StrCat("; validation L1 ", model_l1, " (copy-last ", copy_l1, ")");
  });
}

}  // namespace

Runner AddTrainPredictor(CLI::App& app) {
  auto flags = std::make_shared<TrainFlags>();
  CLI::App* cmd = app.add_subcommand("train-predictor", "train the action-conditioned video predictor");
  AddTrainFlags(cmd, *flags, "configs/train/predictor_small.toml");
  return [flags] { return RunTrainPredictor(*flags); };
}

}  // namespace vmpc::app
