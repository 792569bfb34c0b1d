#include "vmpc/training/predictor_trainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>

#include "vmpc/core/error.h"
#include "vmpc/core/log.h"
#include "vmpc/core/random.h"
#include "vmpc/core/text.h"
#include "vmpc/predictor/grow.h"
#include "vmpc/flow/warp.h"
#include "vmpc/training/image_metrics.h"
#include "vmpc/training/tracking_metrics.h"
#include "vmpc/viz/image.h"

namespace vmpc::training {
namespace fs = std::filesystem;
using predictor::RolloutInput;

struct PredictorTask::Prepared {
  RolloutInput input;
  torch::Tensor targets;  // [N, T, 3, H, W]
};

std::vector<int64_t> PickTrainingWindows(const at::Tensor& obj_pixels, int64_t keep, double motion_share, int context) {
  VMPC_CHECK(obj_pixels.dim() == 5 && obj_pixels.size(4) == 2 && obj_pixels.size(1) > context && context >= 1,
             "PickTrainingWindows: obj_pixels must be [B, L > context, V, N, 2], got ", obj_pixels.sizes());
  const int64_t B = obj_pixels.size(0);
  VMPC_CHECK(keep >= 1 && keep <= B, "PickTrainingWindows: keep must be in [1, ", B, "], got ", keep);
  VMPC_CHECK(motion_share >= 0 && motion_share <= 1, "PickTrainingWindows: motion_share must be in [0, 1], got ",
             motion_share);
  const auto p = obj_pixels.to(torch::kCPU, torch::kFloat32);
  const auto L = p.size(1);
  // [B]: the furthest any object gets from its place in the last context frame
  const auto reach = (p.narrow(1, context, L - context) - p.select(1, context - 1).unsqueeze(1))
                         .norm(2, -1)
                         .reshape({B, -1})
                         .amax(1)
                         .contiguous();
  const float* r = reach.data_ptr<float>();
  std::vector<int64_t> order(static_cast<size_t>(B));
  for (int64_t i = 0; i < B; ++i) order[static_cast<size_t>(i)] = i;
  std::stable_sort(order.begin(), order.end(), [r](int64_t a, int64_t b) { return r[a] > r[b]; });
  const auto moving = static_cast<int64_t>(std::llround(motion_share * static_cast<double>(keep)));
  std::vector<bool> taken(static_cast<size_t>(B), false);
  int64_t n = 0;
  for (int64_t i = 0; i < moving && r[order[static_cast<size_t>(i)]] > 1.0f; ++i, ++n)
    taken[static_cast<size_t>(order[static_cast<size_t>(i)])] = true;
  for (int64_t i = 0; i < B && n < keep; ++i)
    if (!taken[static_cast<size_t>(i)]) taken[static_cast<size_t>(i)] = true, ++n;
  std::vector<int64_t> picked;
  for (int64_t i = 0; i < B; ++i)
    if (taken[static_cast<size_t>(i)]) picked.push_back(i);
  return picked;
}

PredictorTask::PredictorTask(predictor::VideoPredictorOptions model, PredictorTrainOptions o, std::vector<DataSource> data,
                             torch::Device device)
    : model_options_(std::move(model)), options_(o), device_(device) {
  VMPC_CHECK(o.context == 2, "train.context must be 2 (the predictor conditions on two frames), got ", o.context);
  VMPC_CHECK(o.horizon >= 1, "train.horizon must be >= 1, got ", o.horizon);
  VMPC_CHECK(o.batch_size >= 1, "train.batch_size must be >= 1, got ", o.batch_size);
  VMPC_CHECK(o.learning_rate > 0, "train.learning_rate must be > 0, got ", o.learning_rate);
  CheckStepDecay(o.lr_decay_steps, o.lr_decay_factor);
  VMPC_CHECK(o.window_sampling == "uniform" || o.window_sampling == "object_motion", "train.window_sampling '",
             o.window_sampling, "' is not a window sampling; valid values are: uniform, object_motion");
  VMPC_CHECK(o.object_motion_share >= 0 && o.object_motion_share <= 1, "train.object_motion_share must be in [0, 1], got ",
             o.object_motion_share);
  VMPC_CHECK(o.object_weight >= 0, "train.object_weight must be >= 0, got ", o.object_weight);
  VMPC_CHECK(o.object_pairs == "all" || o.object_pairs == "balanced", "train.object_pairs '", o.object_pairs,
             "' is not a way to average the object term; valid values are: all, balanced");
  CheckMaxGradNorm(o.max_grad_norm);
  data_ = LoadTrainData(data, o.validation_fraction);
  // cameras, image size and action bounds from the first dataset
  const auto& first = data_.first();
  VMPC_CHECK(o.window_sampling != "object_motion" || first.dims.N > 0,
             "train.window_sampling = object_motion needs obj_pixels in the data (simulated datasets record them); ",
             "these trajectories have none: use window_sampling = \"uniform\"");
  VMPC_CHECK(o.object_weight == 0 || first.dims.N > 0,
             "train.object_weight > 0 needs obj_pixels in the data (simulated datasets record them); these trajectories ",
             "have none: set train.object_weight = 0");
  info_.camera_names = first.meta.camera_names;
  info_.image_height = first.dims.H;
  info_.image_width = first.dims.W;
  info_.action_low = first.meta.action_low;
  info_.action_high = first.meta.action_high;
  {
    // pooled over every training trajectory of every directory
    std::vector<dataset::StatsPart> parts;
    for (const auto& src : data_.train) parts.push_back({src.index, src.trajectories});
    info_.stats = dataset::ComputeNormStats(parts);
  }
  VMPC_CHECK(model_options_.num_cameras() == static_cast<int64_t>(info_.camera_names.size()) &&
                 model_options_.height() == info_.image_height && model_options_.width() == info_.image_width,
             "internal: model options do not match the data");
  torch::manual_seed(o.seed);  // the initial weights come from the seed too
  net_ = predictor::VideoPredictor(model_options_);
  net_->to(device_);
  optimizer_ = std::make_unique<torch::optim::Adam>(net_->parameters(), torch::optim::AdamOptions(o.learning_rate));
  VMPC_CHECK(o.gan_weight >= 0, "train.gan_weight must be >= 0, got ", o.gan_weight);
  if (o.gan_weight > 0) {
    VMPC_CHECK(o.gan_learning_rate > 0, "train.gan_learning_rate must be > 0, got ", o.gan_learning_rate);
    disc_ = predictor::VideoDiscriminator(predictor::VideoDiscriminatorOptions().widths(o.discriminator_widths));
    disc_->to(device_);
    disc_optimizer_ = std::make_unique<torch::optim::Adam>(disc_->parameters(),
                                                           torch::optim::AdamOptions(o.gan_learning_rate).betas({0.5, 0.999}));
  }

  dataset::LoaderOptions lo;
  lo.window_length = o.context + o.horizon;
  lo.batch_size = o.batch_size;
  lo.seed = DeriveSeed(o.seed, {7});
  lo.num_threads = 0;
  val_loader_ = std::make_unique<dataset::SequenceLoader>(data_.validation, lo);
  if (first.dims.N > 0) {
    lo.seed = DeriveSeed(o.seed, {8});
    train_sample_loader_ = std::make_unique<dataset::SequenceLoader>(data_.train, lo);
  }
  Logger("train-predictor")->info("data: {} dataset(s), {} cameras, {}x{}; model: {} ({:.2f} MMAC per frame)", data.size(),
                                  info_.camera_names.size(), info_.image_height, info_.image_width,
                                  model_options_.transform(), net_->MacsPerFrame() / 1e6);
}

PredictorTask::~PredictorTask() = default;

PredictorTask::Prepared PredictorTask::Prepare(const dataset::Batch& batch) const {
  const int64_t B = batch.images.size(0), L = batch.images.size(1), V = batch.images.size(2);
  const int64_t H = batch.images.size(4), W = batch.images.size(5), T = options_.horizon;
  Prepared p;
  auto seqs = batch.images.to(device_).permute({0, 2, 1, 3, 4, 5}).reshape({B * V, L, 3, H, W});
  p.input.context = seqs.narrow(1, 0, 2);
  p.targets = seqs.narrow(1, 2, T);
  p.input.camera = torch::arange(V, torch::kLong).repeat({B});
  auto states = predictor::NormalizeStates(batch.states.to(device_), info_.stats);
  auto actions = predictor::NormalizeActions(batch.actions.to(device_), info_.stats);
  auto per_camera = [&](const torch::Tensor& t) {
    auto sizes = t.sizes().vec();
    std::vector<int64_t> expanded = {B, V};
    expanded.insert(expanded.end(), sizes.begin() + 1, sizes.end());
    std::vector<int64_t> flat = {B * V};
    flat.insert(flat.end(), sizes.begin() + 1, sizes.end());
    return t.unsqueeze(1).expand(expanded).reshape(flat);
  };
  p.input.state = per_camera(states.select(1, 1));
  p.input.actions = per_camera(actions.narrow(1, 1, T));       // a_1 .. a_T
  p.input.target_states = per_camera(states.narrow(1, 2, T));  // s_2 .. s_{T+1}
  return p;
}

PredictorTask::ObjectTracks PredictorTask::Tracks(const dataset::Batch& batch) const {
  ObjectTracks o;
  if (!batch.obj_pixels.defined()) return o;
  const int64_t B = batch.obj_pixels.size(0), V = batch.obj_pixels.size(2), K = batch.obj_pixels.size(3);
  auto per_sequence = batch.obj_pixels.to(device_).permute({0, 2, 1, 3, 4}).reshape({B * V, -1, K, 2});
  o.start = per_sequence.select(1, options_.context - 1);
  o.truth = per_sequence.narrow(1, options_.context, options_.horizon);
  if (options_.context >= 2) o.before = per_sequence.select(1, options_.context - 2);
  return o;
}

double PredictorTask::loader_wait_seconds() const { return train_loader_ ? train_loader_->wait_seconds() : 0.0; }

Metrics PredictorTask::TrainStep(std::int64_t step) {
  // the rate from the step, not from the optimiser's saved state (which a
  // resume loads): a resumed run continues the configured schedule
  const double lr = StepDecay(options_.learning_rate, options_.lr_decay_steps, options_.lr_decay_factor, step);
  SetAdamLearningRate(*optimizer_, lr);
  const bool by_motion = options_.window_sampling == "object_motion";
  if (!train_loader_)  // object_motion: twice the windows to choose from
    train_loader_ = MakeTrainLoader(data_, options_.context + options_.horizon, (by_motion ? 2 : 1) * options_.batch_size,
                                    options_.seed, options_.loader_threads, shard_rank_, shard_count_, step);
  dataset::Batch batch = train_loader_->Next();
  if (by_motion) {
    const auto picked =
        torch::tensor(PickTrainingWindows(batch.obj_pixels, options_.batch_size, options_.object_motion_share,
                                          options_.context),
                      torch::kLong);
    for (at::Tensor* t : {&batch.images, &batch.actions, &batch.states, &batch.obj_pixels}) *t = t->index_select(0, picked);
  }
  Prepared p = Prepare(batch);
  const ObjectTracks tracks = options_.object_weight > 0 ? Tracks(batch) : ObjectTracks{};
  if (tracks.start.defined())
    p.input.distributions = flow::SplatPoints(tracks.start, info_.image_height, info_.image_width);
  p.input.targets = p.targets;
  p.input.teacher_forcing = TeacherForcingProbability(step, options_.schedule_k);
  p.input.seed = shard_count_ == 1 ? DeriveSeed(options_.seed, {static_cast<std::uint64_t>(step), 1})
                                   : DeriveSeed(options_.seed, {static_cast<std::uint64_t>(step), 1,
                                                                static_cast<std::uint64_t>(shard_rank_)});
  auto out = net_->forward(p.input);
  auto l1 = (out.frames - p.targets).abs().mean();
  auto state = (out.states - p.input.target_states).pow(2).mean();
  auto loss = l1 + options_.tv_weight * out.flow_tv + options_.kl_weight * out.kl + options_.state_weight * state;
  torch::Tensor object;
  if (tracks.start.defined()) {
    object = ObjectTrackingLoss(out.distributions, tracks.start, tracks.truth,
                                options_.object_pairs == "balanced" ? ObjectPairs::kBalanced : ObjectPairs::kAll);
    loss = loss + options_.object_weight * object;
  }
  double d_loss_value = 0, g_gan_value = 0;
  if (disc_) {
    VMPC_CHECK(shard_count_ == 1, "train.gan_weight > 0 is not supported with data-parallel training yet (the "
                                  "discriminator's gradients are not all-reduced); use one process");
    // clips: the last context frame, then the true or the predicted future
    const auto last = p.input.context.narrow(1, 1, 1);
    const auto real = torch::cat({last, p.targets}, 1), fake = torch::cat({last, out.frames}, 1);
    auto d_loss = predictor::LsganDiscriminatorLoss(disc_->forward(real), disc_->forward(fake.detach()));
    disc_optimizer_->zero_grad();
    d_loss.backward();
    disc_optimizer_->step();
    auto g_gan = predictor::LsganGeneratorLoss(disc_->forward(fake));
    loss = loss + options_.gan_weight * g_gan;
    d_loss_value = d_loss.item<double>();
    g_gan_value = g_gan.item<double>();
  }
  const std::optional<double> grad_norm = GuardedStep(loss, *optimizer_, options_.max_grad_norm);
  if (!grad_norm) return {{"loss", std::numeric_limits<double>::quiet_NaN()}};
  Metrics m = {{"loss", loss.item<double>()}, {"l1", l1.item<double>()}, {"kl", out.kl.item<double>()},
               {"flow_tv", out.flow_tv.item<double>()}, {"state_mse", state.item<double>()},
               {"teacher_forcing", p.input.teacher_forcing}, {"learning_rate", lr}, {"grad_norm", *grad_norm}};
  if (object.defined()) m.emplace_back("obj_dist", object.item<double>());
  if (disc_) {
    m.emplace_back("gan_g", g_gan_value);
    m.emplace_back("gan_d", d_loss_value);
  }
  return m;
}

std::pair<double, double> PredictorTask::ValidationL1() {
  torch::NoGradGuard g;
  net_->eval();
  double model = 0, copy = 0;
  for (int k = 0; k < options_.val_batches; ++k) {
    Prepared p = Prepare(val_loader_->Get(k));
    p.input.seed = 0;
    auto out = net_->forward(p.input);
    model += (out.frames.clamp(0, 1) - p.targets).abs().mean().item<double>();
    copy += (p.input.context.select(1, 1).unsqueeze(1) - p.targets).abs().mean().item<double>();
  }
  return {model / options_.val_batches, copy / options_.val_batches};
}

Metrics PredictorTask::Evaluate(std::int64_t step, const std::string& out_dir) {
  const int64_t T = options_.horizon;
  std::vector<double> psnr(T, 0), ssim(T, 0), base_psnr(T, 0), base_ssim(T, 0);
  double l1 = 0, base_l1 = 0, n = 0;
  std::vector<std::vector<viz::Image>> strip;
  std::vector<viz::Image> video;
  const auto to_image = TensorToImage;
  PixelTrackingSums tracking;
  for (int k = 0; k < options_.val_batches; ++k) {
    const dataset::Batch batch = val_loader_->Get(k);
    Prepared p = Prepare(batch);
    p.input.seed = 0;
    // simulated data: a delta at each object's centre in the last context
    // frame, moved with the frames (the planner's designated pixels)
    const ObjectTracks tracks = Tracks(batch);
    const torch::Tensor &obj_start = tracks.start, &obj_truth = tracks.truth;  // [N, K, 2], [N, T, K, 2]
    if (obj_start.defined()) p.input.distributions = flow::SplatPoints(obj_start, info_.image_height, info_.image_width);
    auto out = net_->forward(p.input);
    if (obj_start.defined())
      AddPixelTracking(out.distributions, obj_start, obj_truth, tracking, 1.0, 2.0, tracks.before);
    auto pred = out.frames.clamp(0, 1);
    auto last = p.input.context.select(1, 1);
    for (int64_t t = 0; t < T; ++t) {
      auto truth = p.targets.select(1, t);
      psnr[t] += Psnr(pred.select(1, t), truth).mean().item<double>();
      ssim[t] += Ssim(pred.select(1, t), truth).mean().item<double>();
      base_psnr[t] += Psnr(last, truth).mean().item<double>();
      base_ssim[t] += Ssim(last, truth).mean().item<double>();
    }
    l1 += (pred - p.targets).abs().mean().item<double>();
    base_l1 += (last.unsqueeze(1) - p.targets).abs().mean().item<double>();
    ++n;
    if (k == 0) {
      // strips and video: the sequences in which an object moves the most
      // (simulated data), else whose frames change the most over the horizon
      // (the first few are often a gripper at rest); per sequence the truth,
      // then samples with different latents
      // how far each object gets from its start over the horizon [N, K]
      const torch::Tensor motion =
          obj_start.defined() ? (obj_truth - obj_start.unsqueeze(1)).norm(2, -1).amax(1) : torch::Tensor();
      const auto change = motion.defined() ? motion.amax(1) : (p.targets - last.unsqueeze(1)).abs().mean({1, 2, 3, 4});
      const auto order = std::get<1>(change.sort(0, /*descending=*/true)).to(torch::kCPU);
      const int64_t seqs = std::min<int64_t>(options_.strip_sequences, pred.size(0));
      // with objects, each row marks the object that moves the most: its true
      // centre (green) on the truth, the mean of its moved distribution (red)
      // on the samples
      constexpr std::array<std::uint8_t, 3> kTrue = {0, 255, 0}, kPredicted = {255, 0, 0};
      auto strip_row = [&](const torch::Tensor& frames, const torch::Tensor& marks, int64_t i, int64_t k,
                           std::array<std::uint8_t, 3> colour) {
        std::vector<viz::Image> row = {to_image(p.input.context[i][0]), to_image(p.input.context[i][1])};
        for (int64_t t = 0; t < T; ++t) row.push_back(to_image(frames[i][t]));
        if (marks.defined()) {
          const auto xy = marks[i].select(1, k).to(torch::kCPU);  // [T, 2]
          const auto start = obj_start[i][k].to(torch::kCPU);
          viz::DrawMarker(row[1], start[0].item<double>(), start[1].item<double>(), kTrue, 1);
          for (int64_t t = 0; t < T; ++t)
            viz::DrawMarker(row[2 + t], xy[t][0].item<double>(), xy[t][1].item<double>(), colour, 1);
        }
        return row;
      };
      std::vector<torch::Tensor> samples, sample_means;  // frames; the distributions' means [N, T, K, 2]
      for (int s = 0; s < options_.strip_samples; ++s) {
        RolloutInput one = p.input;
        one.seed = static_cast<std::uint64_t>(s);
        auto o = net_->forward(one);
        samples.push_back(o.frames.clamp(0, 1));
        sample_means.push_back(o.distributions.defined() ? flow::ExpectedPosition(o.distributions) : torch::Tensor());
      }
      for (int64_t q = 0; q < seqs; ++q) {
        const int64_t i = order[q].item<int64_t>();
        const int64_t k = motion.defined() ? motion[i].argmax().item<int64_t>() : 0;
        strip.push_back(strip_row(p.targets, obj_truth, i, k, kTrue));
        for (int s = 0; s < options_.strip_samples; ++s)
          strip.push_back(strip_row(samples[s], sample_means[s], i, k, kPredicted));
      }
      // video: truth | prediction, the same sequences side by side
      for (int64_t t = 0; t < T; ++t) {
        std::vector<viz::Image> row;
        for (int64_t q = 0; q < seqs; ++q) {
          const int64_t i = order[q].item<int64_t>();
          row.push_back(to_image(p.targets[i][t]));
          row.push_back(to_image(pred[i][t]));
        }
        viz::TileOptions to;
        to.pad = 1;
        video.push_back(viz::Tile({row}, to));
      }
    }
  }
  Metrics m;
  double mp = 0, ms = 0, bp = 0, bs = 0;
  for (int64_t t = 0; t < T; ++t) {
    mp += psnr[t] / n;
    ms += ssim[t] / n;
    bp += base_psnr[t] / n;
    bs += base_ssim[t] / n;
  }
  m.emplace_back("l1", l1 / n);
  m.emplace_back("copy_last_l1", base_l1 / n);
  m.emplace_back("psnr", mp / T);
  m.emplace_back("copy_last_psnr", bp / T);
  m.emplace_back("ssim", ms / T);
  m.emplace_back("copy_last_ssim", bs / T);
  for (int64_t t = 0; t < T; ++t) {
    char name[48];  // room for any int64 predicted step: no truncation
    std::snprintf(name, sizeof(name), "psnr_t%02lld", static_cast<long long>(t + 1));
    m.emplace_back(name, psnr[t] / n);
    std::snprintf(name, sizeof(name), "copy_last_psnr_t%02lld", static_cast<long long>(t + 1));
    m.emplace_back(name, base_psnr[t] / n);
    std::snprintf(name, sizeof(name), "ssim_t%02lld", static_cast<long long>(t + 1));
    m.emplace_back(name, ssim[t] / n);
    std::snprintf(name, sizeof(name), "copy_last_ssim_t%02lld", static_cast<long long>(t + 1));
    m.emplace_back(name, base_ssim[t] / n);
  }
  // the designated-pixel cost of the objects that moved, at a few steps, on
  // the validation windows and (prefix train_) as many training windows: equal
  // ratios say the model is too small for the data, a much lower training
  // ratio that it needs more data; still_obj_dist: how far the model drags
  // the objects that stayed put
  PixelTrackingSums train_tracking;
  for (int k = 0; train_sample_loader_ && k < options_.val_batches; ++k) {
    const dataset::Batch batch = train_sample_loader_->Get(k);
    Prepared p = Prepare(batch);
    p.input.seed = 0;
    p.input.keep_masks = false;
    p.input.keep_frames = false;
    const ObjectTracks tracks = Tracks(batch);
    p.input.distributions = flow::SplatPoints(tracks.start, info_.image_height, info_.image_width);
    AddPixelTracking(net_->forward(p.input).distributions, tracks.start, tracks.truth, train_tracking, 1.0, 2.0,
                     tracks.before);
  }
  for (const auto& [prefix, sums] : {std::pair<const char*, const PixelTrackingSums*>{"", &tracking},
                                     std::pair<const char*, const PixelTrackingSums*>{"train_", &train_tracking}}) {
    for (int64_t t = 0; t < static_cast<int64_t>(sums->count.size()); ++t) {
      if (!(t + 1 == 1 || t + 1 == 2 || t + 1 == 4 || t + 1 == 8 || t + 1 == T)) continue;
      auto put = [&, prefix = std::string(prefix)](const char* what, double value) {
        char name[48];
        std::snprintf(name, sizeof(name), "%s%s_t%02lld", prefix.c_str(), what, static_cast<long long>(t + 1));
        m.emplace_back(name, value);
      };
      if (sums->still_count[t] > 0) {
        put("still_obj_dist", sums->still[t] / sums->still_count[t]);
        put("still_stay_put_obj_dist", sums->still_stay_put[t] / sums->still_count[t]);
        put("still_dragged_share", sums->dragged[t] / sums->still_count[t]);
        put("still_objects", sums->still_count[t]);
      }
      if (sums->count[t] <= 0) continue;
      put("obj_dist", sums->model[t] / sums->count[t]);
      put("obj_mean_dist", sums->mean[t] / sums->count[t]);
      put("obj_gain", sums->along[t] / sums->motion[t]);
      put("obj_across", sums->across[t] / sums->count[t]);
      if (sums->onset_count[t] > 0) {
        put("onset_obj_dist", sums->onset[t] / sums->onset_count[t]);
        put("onset_stay_put_obj_dist", sums->onset_stay_put[t] / sums->onset_count[t]);
        put("onset_objects", sums->onset_count[t]);
      }
      put("stay_put_obj_dist", sums->stay_put[t] / sums->count[t]);
      put("moved_objects", sums->count[t]);
    }
  }
  const fs::path samples = fs::path(out_dir) / "samples";
  fs::create_directories(samples);
  viz::TileOptions to;
  to.scale = 2;
  const viz::Image sheet = viz::Tile(strip, to);
  viz::WritePng((samples / ("strip_" + std::to_string(step) + ".png")).string(), sheet);
  viz::WritePng((fs::path(out_dir) / "strip.png").string(), sheet);
  viz::WriteVideo((fs::path(out_dir) / "validation.mp4").string(), video, 3.0, 3);
  return m;
}

std::vector<std::pair<std::string, torch::nn::Module*>> PredictorTask::extra_modules() {
  if (!disc_) return {};
  return {{"discriminator", disc_.get()}};
}

std::vector<std::pair<std::string, torch::optim::Optimizer*>> PredictorTask::extra_optimizers() {
  if (!disc_) return {};
  return {{"discriminator", disc_optimizer_.get()}};
}

void PredictorTask::GrowFrom(const std::string& dir) {
  auto source = predictor::LearnedPredictor::Load(dir, torch::kCPU);
  const auto& si = source->info();
  VMPC_CHECK(si.camera_names == info_.camera_names && si.image_height == info_.image_height &&
                 si.image_width == info_.image_width,
             "--grow-from ", dir, ": the trained predictor sees cameras ", ListString(si.camera_names), " at ",
             si.image_height, "x", si.image_width, ", the data ", ListString(info_.camera_names), " at ",
             info_.image_height, "x", info_.image_width, "; grow it on data of the same cameras");
  predictor::GrowOptions g;
  g.seed = DeriveSeed(options_.seed, {11});
  predictor::CheckGrowth(source->net()->options, model_options_, "--grow-from " + dir);
  auto grown = predictor::GrowPredictor(source->net(), model_options_, g);
  torch::NoGradGuard no_grad;
  auto params = net_->named_parameters();
  for (const auto& p : grown->named_parameters()) params[p.key()].copy_(p.value());  // the optimiser holds net_'s
  info_.stats = si.stats;
  Logger("train-predictor")->info("grown from {}: {} -> {} MMAC per frame", dir, source->net()->MacsPerFrame() / 1e6,
                                  net_->MacsPerFrame() / 1e6);
}

void PredictorTask::Resume(const std::string& out_dir) {
  const std::string toml = out_dir + "/predictor.toml";
  if (!std::filesystem::exists(toml)) return;
  predictor::VideoPredictorOptions options(1, 8, 8);
  predictor::PredictorRunInfo run;
  predictor::ParsePredictorRunToml(toml, &options, &run);
  if (run.stats.action_mean != info_.stats.action_mean || run.stats.action_std != info_.stats.action_std ||
      run.stats.state_mean != info_.stats.state_mean || run.stats.state_std != info_.stats.state_std)
    Logger("train-predictor")->info("keeping the normalisation of {} (the run was trained with it), not this data's",
                                    toml);
  info_.stats = run.stats;
}

void PredictorTask::Export(const std::string& out_dir) { predictor::LearnedPredictor::Save(out_dir, net_, info_); }

}  // namespace vmpc::training
