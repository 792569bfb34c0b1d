#include "vmpc/training/registration_trainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>

#include "vmpc/core/error.h"
#include "vmpc/core/log.h"
#include "vmpc/core/random.h"
#include "vmpc/flow/patch.h"
#include "vmpc/flow/warp.h"
#include "vmpc/viz/image.h"

namespace vmpc::training {
namespace fs = std::filesystem;
using registration::PhotometricLoss;
using registration::SecondOrderSmoothness;

double DecayedLearningRate(const RegistrationTrainOptions& options, std::int64_t step) {
  return StepDecay(options.learning_rate, options.lr_decay_steps, options.lr_decay_factor, step);
}

FramePair DrawFramePair(Rng& rng, int window, int h_max, double motion_share, const at::Tensor& obj_pixels) {
  VMPC_CHECK(h_max >= 1 && h_max < window, "DrawFramePair: h_max must be in [1, window - 1], got ", h_max,
             " for a window of ", window);
  if (obj_pixels.defined() && motion_share > 0 && rng.Bernoulli(motion_share)) {
    VMPC_CHECK(obj_pixels.dim() == 3 && obj_pixels.size(0) == window && obj_pixels.size(2) == 2,
               "DrawFramePair: obj_pixels must be [window, N, 2], got ", obj_pixels.sizes());
    const auto p = obj_pixels.to(torch::kCPU, torch::kFloat32).contiguous();
    const auto px = p.accessor<float, 3>();
    const int64_t N = p.size(1);
    std::vector<FramePair> moved;
    for (int h = 1; h <= h_max; ++h)
      for (int t = 0; t + h < window; ++t)
        for (int64_t j = 0; j < N; ++j)
          if (std::hypot(px[t + h][j][0] - px[t][j][0], px[t + h][j][1] - px[t][j][1]) > 1.0) {
            moved.push_back({t, h});
            break;
          }
    if (!moved.empty()) return moved[static_cast<size_t>(rng.Int(0, static_cast<int64_t>(moved.size()) - 1))];
  }
  const int h = static_cast<int>(rng.Int(1, h_max));
  return {static_cast<int>(rng.Int(0, window - 1 - h)), h};
}

RegistrationTask::RegistrationTask(registration::RegistrationNetOptions model, RegistrationTrainOptions o,
                                   std::vector<DataSource> data, torch::Device device)
    : model_options_(std::move(model)), options_(std::move(o)), device_(device) {
  VMPC_CHECK(options_.batch_size >= 1, "train.batch_size must be >= 1, got ", options_.batch_size);
  VMPC_CHECK(options_.learning_rate > 0, "train.learning_rate must be > 0, got ", options_.learning_rate);
  CheckMaxGradNorm(options_.max_grad_norm);
  CheckStepDecay(options_.lr_decay_steps, options_.lr_decay_factor);
  VMPC_CHECK(options_.pair_sampling == "uniform" || options_.pair_sampling == "object_motion",
             "train.pair_sampling '", options_.pair_sampling, "' is not a pair sampling; valid values are: uniform, object_motion");
  VMPC_CHECK(options_.object_motion_share >= 0 && options_.object_motion_share <= 1,
             "train.object_motion_share must be in [0, 1], got ", options_.object_motion_share);
  data_ = LoadTrainData(data, options_.validation_fraction);
  const int shortest = data_.shortest_trajectory;
  window_ = options_.window > 0 ? options_.window : shortest;
  VMPC_CHECK(window_ >= 2 && window_ <= shortest, "train.window must be in [2, ", shortest, "] (the shortest trajectory), got ",
             window_);
  const auto& first = data_.first();
  info_.camera_names = first.meta.camera_names;
  info_.image_height = first.dims.H;
  info_.image_width = first.dims.W;
  VMPC_CHECK(info_.image_height % 8 == 0 && info_.image_width % 8 == 0, "registration: image size ", info_.image_height,
             "x", info_.image_width, " must be divisible by 8");
  const int coarsest = 1 << std::max(0, options_.photometric_levels - 1);
  VMPC_CHECK(options_.photometric_levels >= 1 && info_.image_height % coarsest == 0 && info_.image_width % coarsest == 0,
             "train.photometric_levels must be >= 1 with the image size divisible by 2^(levels - 1); got ",
             options_.photometric_levels, " for ", info_.image_height, "x", info_.image_width, " images");
  VMPC_CHECK(options_.photometric != "census" ||
                 2 * options_.census_radius + 1 < std::min(info_.image_height, info_.image_width) / coarsest,
             "train.photometric_levels = ", options_.photometric_levels, ": the coarsest level (",
             info_.image_height / coarsest, "x", info_.image_width / coarsest, ") is too small for census windows of radius ",
             options_.census_radius, "; use fewer levels or a smaller train.census_radius");
  VMPC_CHECK(options_.object_flow_weight >= 0, "train.object_flow_weight must be >= 0, got ", options_.object_flow_weight);
  VMPC_CHECK(options_.object_flow_weight == 0 || first.dims.N > 0,
             "train.object_flow_weight > 0 needs obj_pixels in the data (simulated datasets record them); these ",
             "trajectories have none: set train.object_flow_weight = 0");
  VMPC_CHECK(options_.pair_sampling != "object_motion" || first.dims.N > 0,
             "train.pair_sampling = object_motion needs obj_pixels in the data (simulated datasets record them); ",
             "these trajectories have none: use pair_sampling = \"uniform\"");
  torch::manual_seed(options_.seed);  // the initial weights come from the seed too
  net_ = registration::RegistrationNet(model_options_);
  if (!options_.init_from.empty()) {
    std::unique_ptr<registration::LearnedRegistration> from;
    try {
      from = registration::LearnedRegistration::Load(options_.init_from, torch::kCPU);
    } catch (const Error& e) {
      Fail("train.init_from: ", e.what());
    }
    VMPC_CHECK(from->image_height() == info_.image_height && from->image_width() == info_.image_width,
               "train.init_from: ", options_.init_from, " was trained on ", from->image_height(), "x",
               from->image_width(), " images, this data is ", info_.image_height, "x", info_.image_width);
    registration::WarmStart(*net_, *from->net());
    Logger("train-registration")->info("weights warm-started from {}", options_.init_from);
  }
  net_->to(device_);
  optimizer_ = std::make_unique<torch::optim::Adam>(net_->parameters(), torch::optim::AdamOptions(options_.learning_rate));
  dataset::LoaderOptions lo;
  lo.window_length = window_;
  lo.batch_size = options_.batch_size;
  lo.seed = DeriveSeed(options_.seed, {7});
  lo.num_threads = 0;
  val_loader_ = std::make_unique<dataset::SequenceLoader>(data_.validation, lo);
  Logger("train-registration")->info("data: {} dataset(s), {} cameras, {}x{}, windows of {} frames; model: {:.1f} MMAC",
                                     data.size(), info_.camera_names.size(), info_.image_height, info_.image_width, window_,
                                     net_->Macs(info_.image_height, info_.image_width) / 1e6);
}

RegistrationTask::~RegistrationTask() = default;

namespace {

/// Objects in sight in both frames: the centre p_a in a and p_c in c shows the
/// same colour (mean absolute RGB difference under 0.1 in [0, 1]); the gripper
/// hides most pushed objects at some point, and there nothing can find them.
torch::Tensor InSight(const torch::Tensor& a, const torch::Tensor& p_a, const torch::Tensor& c,
                      const torch::Tensor& p_c) {
  constexpr double kSameColour = 0.1;
  return (flow::SampleAt(a, p_a) - flow::SampleAt(c, p_c)).abs().mean(-1) < kSameColour;
}

/// train.object_flow_weight's term: the mean end-point error (px) of the flows
/// at the recorded object centres of the batch's pairs, both directions.
torch::Tensor ObjectFlowError(const torch::Tensor& a, const torch::Tensor& c, const torch::Tensor& f_ac,
                               const torch::Tensor& f_ca, const dataset::Batch& batch) {
  // the pairs' object centres, rows in the order of a and c: example-major, then camera
  const int64_t B = batch.obj_pixels.size(0), V = batch.obj_pixels.size(2);
  VMPC_CHECK(static_cast<int64_t>(batch.picked.size()) == B, "ObjectFlowError: the batch has no picked frames");
  std::vector<torch::Tensor> src, dst;
  for (int64_t b = 0; b < B; ++b)
    for (int64_t v = 0; v < V; ++v) {
      src.push_back(batch.obj_pixels[b][batch.picked[b][2 * v]][v]);
      dst.push_back(batch.obj_pixels[b][batch.picked[b][2 * v + 1]][v]);
    }
  const auto p_a = torch::stack(src).to(a.device(), torch::kFloat32), p_c = torch::stack(dst).to(a.device(), torch::kFloat32);
  const int64_t H = a.size(2), W = a.size(3);
  auto inside = [&](const torch::Tensor& p) {
    const auto x = p.select(-1, 0), y = p.select(-1, 1);
    return (x >= 0) & (x <= W - 1) & (y >= 0) & (y <= H - 1);
  };
  const auto weight = (inside(p_a) & inside(p_c) & InSight(a, p_a, c, p_c)).to(torch::kFloat32);
  // f_ac lives on c's grid (a point d of c is at d + f_ac(d) in a), f_ca on a's
  auto epe = [](const torch::Tensor& e) { return (e.pow(2).sum(-1) + 1e-6).sqrt(); };
  const auto e = epe(p_c + flow::SampleAt(f_ac, p_c) - p_a) + epe(p_a + flow::SampleAt(f_ca, p_a) - p_c);
  return (e * weight).sum() / weight.sum().clamp_min(1.0);
}

}  // namespace

double RegistrationTask::loader_wait_seconds() const { return train_loader_ ? train_loader_->wait_seconds() : 0.0; }

Metrics RegistrationTask::TrainStep(std::int64_t step) {
  // the rate from the step, not from the optimiser's saved state: a resumed
  // run continues the same schedule
  const double lr = DecayedLearningRate(options_, step);
  SetAdamLearningRate(*optimizer_, lr);
  if (!train_loader_) {
    // only the frames of the pairs are read: per camera v, frames 2v and
    // 2v + 1 of the batch are (t, t + h) — per example, t uniform over the
    // window and h uniform in {1..h_max} (or, with train.pair_sampling =
    // object_motion, often a pair where an object moved)
    const double share = options_.pair_sampling == "object_motion" ? options_.object_motion_share : 0.0;
    const int64_t V = static_cast<int64_t>(info_.camera_names.size());
    const int count = shard_count_;
    dataset::FramePicker pick = [this, share, V, count](std::int64_t k, int b, const at::Tensor& obj_pixels) {
      const std::int64_t at_step = k / count;  // batch k = step · count + rank
      const int h_max = std::min(registration::HMax(options_.curriculum, at_step), window_ - 1);
      Rng rng(DeriveSeed(options_.seed, {static_cast<std::uint64_t>(k), 2, static_cast<std::uint64_t>(b)}));
      std::vector<int> frames;
      for (int64_t v = 0; v < V; ++v) {
        const auto [t, h] =
            DrawFramePair(rng, window_, h_max, share, share > 0 ? obj_pixels.select(1, v) : at::Tensor());
        frames.push_back(t);
        frames.push_back(t + h);
      }
      return frames;
    };
    train_loader_ = MakeTrainLoader(data_, window_, options_.batch_size, options_.seed, options_.loader_threads,
                                    shard_rank_, shard_count_, step, std::move(pick));
  }
  const dataset::Batch batch = train_loader_->Next();
  const int64_t B = batch.images.size(0), P = batch.images.size(1), V = batch.images.size(2);
  const int h_max = std::min(registration::HMax(options_.curriculum, step), window_ - 1);
  std::vector<int64_t> src_index, dst_index;
  for (int64_t b = 0; b < B; ++b)
    for (int64_t v = 0; v < V; ++v) {
      src_index.push_back((b * P + 2 * v) * V + v);
      dst_index.push_back((b * P + 2 * v + 1) * V + v);
    }
  auto frames = batch.images.to(device_).reshape({-1, 3, info_.image_height, info_.image_width});
  auto a = frames.index_select(0, torch::tensor(src_index, torch::kLong).to(device_));
  auto c = frames.index_select(0, torch::tensor(dst_index, torch::kLong).to(device_));
  // both directions in one batch
  auto flows = net_->forward(torch::cat({a, c}), torch::cat({c, a}));
  const int64_t M = a.size(0);
  auto f_ac = flows.narrow(0, 0, M), f_ca = flows.narrow(0, M, M);
  torch::Tensor mask_ac, mask_ca, fb = torch::zeros({}, flows.options());
  if (options_.forward_backward) {
    mask_ac = registration::NonOccludedMask(f_ac, f_ca);
    mask_ca = registration::NonOccludedMask(f_ca, f_ac);
    fb = registration::ForwardBackwardLoss(f_ac, f_ca, mask_ac) + registration::ForwardBackwardLoss(f_ca, f_ac, mask_ca);
  }
  auto data_term = [&](const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& f, const torch::Tensor& m) {
    return options_.photometric == "census" ? registration::CensusLoss(x, y, f, m, options_.census_radius)
                                            : PhotometricLoss(x, y, f, m);
  };
  // level 0 is the full resolution; levels >= 1 pool images, flows and masks
  torch::Tensor photo;
  for (int l = 0; l < options_.photometric_levels; ++l) {
    using registration::PoolFlow;
    using registration::PoolImage;
    const auto al = PoolImage(a, l), cl = PoolImage(c, l);
    auto pooled_mask = [l](const torch::Tensor& m) { return m.defined() ? PoolImage(m, l) : m; };  // the share not occluded
    const auto level = data_term(al, cl, PoolFlow(f_ac, l), pooled_mask(mask_ac)) +
                       data_term(cl, al, PoolFlow(f_ca, l), pooled_mask(mask_ca));
    photo = l == 0 ? level : photo + level;
  }
  // edge-aware: f_ac lives on c's pixel grid, f_ca on a's
  auto smooth = options_.smoothness_edge_weight > 0
                    ? SecondOrderSmoothness(flows, torch::cat({c, a}), options_.smoothness_edge_weight)
                    : SecondOrderSmoothness(flows);
  auto loss = photo + options_.smoothness_weight * smooth + options_.forward_backward_weight * fb;
  Metrics out;
  if (options_.object_flow_weight > 0) {
    const auto object = ObjectFlowError(a, c, f_ac, f_ca, batch);
    loss = loss + options_.object_flow_weight * object;
    out.emplace_back("object_flow", object.item<double>());
  }
  const std::optional<double> grad_norm = GuardedStep(loss, *optimizer_, options_.max_grad_norm);
  if (!grad_norm) return {{"loss", std::numeric_limits<double>::quiet_NaN()}};
  out.insert(out.begin(), {{"loss", loss.item<double>()}, {"photometric", photo.item<double>()},
                           {"smoothness", smooth.item<double>()}, {"forward_backward", fb.item<double>()},
                           {"h_max", static_cast<double>(h_max)}, {"learning_rate", lr}, {"grad_norm", *grad_norm}});
  return out;
}

Metrics RegistrationTask::Evaluate(std::int64_t step, const std::string& out_dir) {
  const int H = info_.image_height, W = info_.image_width;
  Metrics m;
  double photo = 0, photo_zero = 0;
  int photo_n = 0;
  // per horizon: Σ error, Σ zero-flow error, count, over the moved objects (all, and those in sight)
  // (and every pair's two errors, for the medians and the share tracked better)
  struct Tally {
    double err = 0, zero = 0, count = 0;
    std::vector<float> errs, zeros;
    void Add(const torch::Tensor& e, const torch::Tensor& z, const torch::Tensor& weight) {
      err += (e * weight).sum().item<double>();
      zero += (z * weight).sum().item<double>();
      count += weight.sum().item<double>();
      auto append = [&](std::vector<float>& to, const torch::Tensor& x) {
        const auto picked = x.masked_select(weight > 0).to(torch::kCPU, torch::kFloat32).contiguous();
        to.insert(to.end(), picked.data_ptr<float>(), picked.data_ptr<float>() + picked.numel());
      };
      append(errs, e);
      append(zeros, z);
    }
  };
  auto median = [](std::vector<float> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return static_cast<double>(v[v.size() / 2]);
  };
  std::vector<Tally> moved_tally(options_.track_horizons.size()), seen_tally(options_.track_horizons.size()),
      patch_tally(options_.track_horizons.size());
  const int patch = flow::PatchSize(H);
  std::vector<std::vector<viz::Image>> strip(3);
  const auto to_image = TensorToImage;
  for (int k = 0; k < options_.val_batches; ++k) {
    const dataset::Batch batch = val_loader_->Get(k);
    const int64_t B = batch.images.size(0), V = batch.images.size(2);
    auto images = batch.images.to(device_);  // [B, L, V, 3, H, W]
    // every pair (t, t + h) of the window: moved objects are a few percent of
    // the pairs, so one t per window gave a few dozen of them
    for (size_t hi = 0; hi < options_.track_horizons.size(); ++hi) {
      const int h = options_.track_horizons[hi];
      for (int t = 0; t + h < window_; ++t) {
        auto a = images.select(1, t).reshape({B * V, 3, H, W}), c = images.select(1, t + h).reshape({B * V, 3, H, W});
        auto f = net_->forward(a, c);  // warp(a, f) ≈ c: a point d of c is at d + f(d) in a
        if (h == 1) {
          photo += PhotometricLoss(a, c, f).item<double>();
          photo_zero += PhotometricLoss(a, c, torch::zeros_like(f)).item<double>();
          ++photo_n;
        }
        if (!batch.obj_pixels.defined()) continue;
        const int64_t N = batch.obj_pixels.size(3);
        auto p_src = batch.obj_pixels.select(1, t).to(device_).reshape({B * V, N, 2});
        auto p_dst = batch.obj_pixels.select(1, t + h).to(device_).reshape({B * V, N, 2});
        auto found = p_dst + flow::SampleAt(f, p_dst);
        auto e = (found - p_src).norm(2, -1), z = (p_dst - p_src).norm(2, -1);
        // objects that moved: the rest are tracked by the zero flow for free
        auto moved = (z > 1.0).to(torch::kFloat32);
        moved_tally[hi].Add(e, z, moved);
        // the planner's estimate (docs/design.md section 6): d + the median of the flow over the patch at d
        {
          const auto f_cpu = f.to(torch::kCPU, torch::kFloat32), dst = p_dst.to(torch::kCPU, torch::kFloat64).contiguous();
          const auto d = dst.accessor<double, 3>();
          auto patch_found = torch::empty({B * V, N, 2}, torch::kFloat64);
          auto pf = patch_found.accessor<double, 3>();
          for (int64_t i = 0; i < B * V; ++i)
            for (int64_t j = 0; j < N; ++j) {
              const auto med = flow::PatchMedian(f_cpu[i], {d[i][j][0], d[i][j][1]}, patch);
              pf[i][j][0] = d[i][j][0] + med[0];
              pf[i][j][1] = d[i][j][1] + med[1];
            }
          const auto e_patch = (patch_found.to(p_src.device(), torch::kFloat32) - p_src).norm(2, -1);
          patch_tally[hi].Add(e_patch, z, moved);
        }
        // and of those, the ones in sight in both frames
        auto same = InSight(a, p_src, c, p_dst);
        seen_tally[hi].Add(e, z, moved * same.to(torch::kFloat32));
      }
    }
    if (k == 0) {
      // strips: frames, warped to the first frame, warped to the last frame
      auto seq = images[0].select(1, 0);  // camera 0: [L, 3, H, W]
      const int64_t L = seq.size(0);
      std::vector<int64_t> ts;
      for (int64_t t = 0; t < L; t += std::max<int64_t>(1, L / 8)) ts.push_back(t);
      auto pick = seq.index_select(0, torch::tensor(ts, torch::kLong).to(device_));
      auto first = seq[0].unsqueeze(0).expand_as(pick), last = seq[L - 1].unsqueeze(0).expand_as(pick);
      auto to_first = flow::Warp(pick, net_->forward(pick, first.contiguous()));
      auto to_last = flow::Warp(pick, net_->forward(pick, last.contiguous()));
      for (size_t i = 0; i < ts.size(); ++i) {
        strip[0].push_back(to_image(pick[i]));
        strip[1].push_back(to_image(to_first[i]));
        strip[2].push_back(to_image(to_last[i]));
      }
    }
  }
  m.emplace_back("photometric_h1", photo / std::max(1, photo_n));
  m.emplace_back("zero_flow_photometric_h1", photo_zero / std::max(1, photo_n));
  auto emit = [&](const Tally& t, const char* kind, int h) {
    if (t.count <= 0) return;
    char name[48];
    std::snprintf(name, sizeof(name), "track_err%s_h%02d", kind, h);
    m.emplace_back(name, t.err / t.count);
    std::snprintf(name, sizeof(name), "zero_flow_track_err%s_h%02d", kind, h);
    m.emplace_back(name, t.zero / t.count);
    std::snprintf(name, sizeof(name), "moving%s_pairs_h%02d", kind, h);
    m.emplace_back(name, t.count);
    if (std::string(kind) != "_visible") {
      std::snprintf(name, sizeof(name), "track_err%s_median_h%02d", kind, h);
      m.emplace_back(name, median(t.errs));
      std::snprintf(name, sizeof(name), "zero_flow_track_err%s_median_h%02d", kind, h);
      m.emplace_back(name, median(t.zeros));
      size_t better = 0;
      for (size_t i = 0; i < t.errs.size(); ++i) better += t.errs[i] < t.zeros[i];
      std::snprintf(name, sizeof(name), "tracked_better_share%s_h%02d", kind, h);  // than by the zero flow
      m.emplace_back(name, static_cast<double>(better) / static_cast<double>(t.errs.size()));
    }
  };
  for (size_t hi = 0; hi < options_.track_horizons.size(); ++hi) {
    emit(moved_tally[hi], "", options_.track_horizons[hi]);
    emit(seen_tally[hi], "_visible", options_.track_horizons[hi]);
    emit(patch_tally[hi], "_patch", options_.track_horizons[hi]);
  }
  const fs::path samples = fs::path(out_dir) / "samples";
  fs::create_directories(samples);
  viz::TileOptions to;
  to.scale = 2;
  const viz::Image sheet = viz::Tile(strip, to);
  viz::WritePng((samples / ("warped_" + std::to_string(step) + ".png")).string(), sheet);
  viz::WritePng((fs::path(out_dir) / "warped.png").string(), sheet);
  return m;
}

void RegistrationTask::Export(const std::string& out_dir) {
  registration::LearnedRegistration::Save(out_dir, net_, info_);
}

}  // namespace vmpc::training
