// vmpc train-predictor: the action-conditioned video predictor.
#include "commands.h"
#include "train_config.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/dataset/index.h"

#include <filesystem>
#include <functional>

namespace vmpc::app {
namespace {

struct TrainPredictorFlags {
  TrainFlags train;
  std::string grow_from;  ///< a trained predictor's run folder
};

// --grow-from: the run starts as the trained predictor grown to the config's
// model, at the trained run's step, with its metrics so far and a fresh
// optimiser (its moments have the old shapes); then it trains as a resumed
// run.  Everything is checked before anything is written; the returned step
// writes the run's first checkpoint once the run folder is locked.
std::function<void()> GrowRun(training::PredictorTask& task, const std::string& from, const std::string& out) {
  namespace fs = std::filesystem;
  VMPC_CHECK(!fs::exists(fs::path(out) / "checkpoint.pt"), "--grow-from: ", out, " already holds a training run "
             "(checkpoint.pt); choose a new --out, or continue that run with --resume alone");
  const std::int64_t steps = training::CheckpointSteps(from);
  task.GrowFrom(from);
  return [&task, from, out, steps] {
    if (fs::exists(fs::path(from) / "metrics.csv"))
      WriteTextFile((fs::path(out) / "metrics.csv").string(), ReadTextFile((fs::path(from) / "metrics.csv").string()));
    training::SaveCheckpoint(task, out, steps);
  };
}

int RunTrainPredictor(const TrainPredictorFlags& grow) {
  const TrainFlags& flags = grow.train;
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
  VMPC_CHECK(grow.grow_from.empty() || !flags.resume, "--grow-from starts a run from a trained one and --resume "
             "continues a run: give one of them (a grown run continues with --resume alone)");
  const torch::Device device = training::ParseDevice(loop.device);
  const distributed::DistributedOptions dist = ReadDistributedOptions(cfg);
  cfg.CheckAllUsed();
  predictor::CheckOptions(m, cfg.source());
  VMPC_CHECK(o.gan_weight == 0 || dist.world_size <= 1, cfg.source(), ": train.gan_weight > 0 is not supported with "
             "data-parallel training yet; train in one process (world size ", dist.world_size, ")");

  VMPC_CHECK(grow.grow_from.empty() || !dist.enabled(), "--grow-from runs in one process (world size ",
             dist.world_size, "); grow first, then continue the grown run with --resume on every rank");

  training::PredictorTask task(m, o, data, device);
  std::function<void()> start;
  if (!grow.grow_from.empty()) {
    start = GrowRun(task, grow.grow_from, loop.out_dir);
    loop.resume = true;  // from the checkpoint that `start` writes
  }
  return RunTrainTask(
      task, loop, cfg, data, dist,
      [&task] {
        const auto [model_l1, copy_l1] = task.ValidationL1();
        return StrCat("; validation L1 ", model_l1, " (copy-last ", copy_l1, ")");
      },
      start);
}

}  // namespace

Runner AddTrainPredictor(CLI::App& app) {
  auto flags = std::make_shared<TrainPredictorFlags>();
  CLI::App* cmd = app.add_subcommand("train-predictor", "train the action-conditioned video predictor");
  AddTrainFlags(cmd, flags->train, "configs/train/predictor_small.toml");
  cmd->add_option("--grow-from", flags->grow_from,
                  "start from this trained predictor's run folder, grown to the config's wider levels, larger "
                  "kernels or added latent: it predicts what the trained one does, and keeps its step count");
  return [flags] { return RunTrainPredictor(*flags); };
}

}  // namespace vmpc::app
