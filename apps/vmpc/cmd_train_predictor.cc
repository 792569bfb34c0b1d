// vmpc train-predictor: the action-conditioned video predictor.
#include "commands.h"
#include "train_config.h"
#include "vmpc/core/error.h"
#include "vmpc/dataset/index.h"

namespace vmpc::app {
namespace {

int RunTrainPredictor(const TrainFlags& flags) {
  ConfigReader cfg = StartCommand(flags.common);
  OverrideIf(cfg, "train.steps", flags.steps);
  OverrideIf(cfg, "train.device", flags.device);
  const auto data = ParseDataFlags(flags.data);
  // the model is shaped by the data: cameras and image size come from it
  const auto first = dataset::IndexDataset(data.front().dir);
  VMPC_CHECK(!first.trajectories.empty(), data.front().dir, ": no valid trajectories");
  const auto& dims = first.trajectories.front().dims;
  predictor::VideoPredictorOptions m(dims.C, dims.H, dims.W);
  m.encoder_widths(cfg.Get<std::vector<std::int64_t>>("model.encoder_widths", m.encoder_widths()));
  m.encoder_lstm(cfg.Get<std::vector<std::int64_t>>("model.encoder_lstm", m.encoder_lstm()));
  m.decoder_widths(cfg.Get<std::vector<std::int64_t>>("model.decoder_widths", m.decoder_widths()));
  m.kernel_size(cfg.Get<std::int64_t>("model.kernel_size", m.kernel_size()));
  m.layer_norm(cfg.Get("model.layer_norm", m.layer_norm()));
  m.transform(cfg.Get<std::string>("model.transform", m.transform()));
  m.num_flows(cfg.Get<std::int64_t>("model.num_flows", m.num_flows()));
  m.num_cdna_kernels(cfg.Get<std::int64_t>("model.num_cdna_kernels", m.num_cdna_kernels()));
  m.cdna_kernel_size(cfg.Get<std::int64_t>("model.cdna_kernel_size", m.cdna_kernel_size()));
  m.mask_init(cfg.Get<std::string>("model.mask_init", m.mask_init()));
  m.nz(cfg.Get<std::int64_t>("model.nz", m.nz()));
  m.camera_embedding(cfg.Get<std::int64_t>("model.camera_embedding", m.camera_embedding()));
  m.prior(cfg.Get<std::string>("model.prior", m.prior()));
  m.prior_hidden(cfg.Get<std::int64_t>("model.prior_hidden", m.prior_hidden()));
  m.shared_views(cfg.Get("model.shared_views", m.shared_views()));
  training::PredictorTrainOptions o;
  o.context = cfg.Get("train.context", o.context);
  o.horizon = cfg.Get("train.horizon", o.horizon);
  o.batch_size = cfg.Get("train.batch_size", o.batch_size);
  o.learning_rate = cfg.Get("train.learning_rate", o.learning_rate);
  o.kl_weight = cfg.Get("train.kl_weight", o.kl_weight);
  o.tv_weight = cfg.Get("train.tv_weight", o.tv_weight);
  o.state_weight = cfg.Get("train.state_weight", o.state_weight);
  o.schedule_k = cfg.Get("train.schedule_k", o.schedule_k);
  o.seed = static_cast<std::uint64_t>(cfg.Get<std::int64_t>("train.seed", 0));
  o.loader_threads = cfg.Get("train.loader_threads", o.loader_threads);
  o.validation_fraction = cfg.Get("train.validation_fraction", o.validation_fraction);
  o.val_batches = cfg.Get("train.val_batches", o.val_batches);
  o.strip_samples = cfg.Get("train.strip_samples", o.strip_samples);
  o.strip_sequences = cfg.Get("train.strip_sequences", o.strip_sequences);
  VMPC_CHECK(o.strip_samples >= 0 && o.strip_sequences >= 1, cfg.source(),
             ": train.strip_samples must be >= 0 and train.strip_sequences >= 1, got ", o.strip_samples, " and ",
             o.strip_sequences);
  o.window_sampling = cfg.Get<std::string>("train.window_sampling", o.window_sampling);
  o.object_motion_share = cfg.Get("train.object_motion_share", o.object_motion_share);
  o.gan_weight = cfg.Get("train.gan_weight", o.gan_weight);
  o.gan_learning_rate = cfg.Get("train.gan_learning_rate", o.gan_learning_rate);
  o.discriminator_widths = cfg.Get<std::vector<std::int64_t>>("train.discriminator_widths", o.discriminator_widths);
  const torch::Device device = training::ParseDevice(cfg.Get<std::string>("train.device", "cpu"));
  training::TrainLoopOptions loop = ReadLoopOptions(cfg, flags);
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
