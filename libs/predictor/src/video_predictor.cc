#include "vmpc/predictor/video_predictor.h"

#include <torch/torch.h>

#include "vmpc/core/error.h"
#include "vmpc/core/text.h"
#include "vmpc/flow/warp.h"

#include "flow_step.h"
#include "upsample.h"

namespace vmpc::predictor {
namespace F = torch::nn::functional;

namespace {

// leaky, so that no decoder channel dies for good: the flow and mask heads
// read them, and a dead decoder leaves only spatially constant transforms
torch::Tensor Act(const torch::Tensor& x) { return torch::leaky_relu(x, 0.2); }

torch::Tensor Up2(const torch::Tensor& x, int64_t H, int64_t W) {
  // the trainer's plain layout: one separable pass each way (upsample.h)
  if (H == 2 * x.size(2) && W == 2 * x.size(3) && detail::Upsample2xApplies(x)) return detail::Upsample2x(x);
  return F::interpolate(x, F::InterpolateFuncOptions().size(std::vector<int64_t>{H, W}).mode(torch::kBilinear).align_corners(false));
}

// the flows' total variation [N, 2·nf·2, H, W] -> a scalar: mean |vertical
// differences| + mean |horizontal differences| (a training loss term)
torch::Tensor TotalVariation(const torch::Tensor& flows) {
  const int64_t H = flows.size(2), W = flows.size(3);
  return (flows.narrow(2, 1, H - 1) - flows.narrow(2, 0, H - 1)).abs().mean() +
         (flows.narrow(3, 1, W - 1) - flows.narrow(3, 0, W - 1)).abs().mean();
}

// Per-sample kernels [N, K, k, k] applied to x [N, C, H, W] -> [N, K, C, H, W].
torch::Tensor ApplyKernels(const torch::Tensor& x, const torch::Tensor& kernels) {
  const int64_t N = x.size(0), C = x.size(1), H = x.size(2), W = x.size(3), K = kernels.size(1), k = kernels.size(2);
  auto weight = kernels.unsqueeze(2).expand({N, K, C, k, k}).transpose(1, 2).reshape({N * C * K, 1, k, k});
  auto out = F::conv2d(x.reshape({1, N * C, H, W}), weight, F::Conv2dFuncOptions().padding(k / 2).groups(N * C));
  return out.view({N, C, K, H, W}).transpose(1, 2);
}

// model.carry_flows: the per-step motion the flow heads predict at half
// resolution (full-resolution pixels), the flows averaged under their masks —
// those of the current frame as they are, those of the frame before (two
// steps) halved, the backgrounds' zero — then moved along itself, so that it
// sits where the content it describes goes next (docs/design.md, "Growing the
// predictor"). heads [N, M + 4·nf, h, w] -> [N, 2, h, w].
torch::Tensor CarriedMotion(const torch::Tensor& heads, int64_t M, int64_t nf) {
  const int64_t N = heads.size(0), h = heads.size(2), w = heads.size(3);
  const auto mask = torch::softmax(heads.narrow(1, 0, M), 1);
  const auto flows = heads.narrow(1, M, 4 * nf).reshape({N, 2 * nf, 2, h, w});
  auto share = mask.narrow(1, 0, 2 * nf);
  share = torch::cat({share.narrow(1, 0, nf), share.narrow(1, nf, nf) * 0.5}, 1);
  const auto motion = (flows * share.unsqueeze(2)).sum(1);  // [N, 2, h, w]
  return flow::Sample(motion, flow::SamplingGrid(motion * 0.5));  // half-resolution pixels
}

}  // namespace

void CheckOptions(const VideoPredictorOptions& o, const std::string& where) {
  constexpr int64_t kMaxWidth = 4096;
  const auto& enc = o.encoder_widths();
  const auto levels = static_cast<int64_t>(enc.size());
  VMPC_CHECK(levels >= 2 && levels <= 8, where, ": model.encoder_widths must list 2 to 8 levels (each halves the "
             "image), got ", ListString(enc));
  for (int64_t w : enc)
    VMPC_CHECK(w >= 1 && w <= kMaxWidth, where, ": model.encoder_widths entries must be 1 to ", kMaxWidth,
               " channels, got ", ListString(enc));
  VMPC_CHECK(static_cast<int64_t>(o.encoder_lstm().size()) == levels, where, ": model.encoder_lstm must have ", levels,
             " entries (one per level of model.encoder_widths), got ", ListString(o.encoder_lstm()));
  for (int64_t l : o.encoder_lstm())
    VMPC_CHECK(l == 0 || l == 1, where, ": model.encoder_lstm entries must be 0 (a convolution) or 1 (a conv-LSTM), "
               "got ", ListString(o.encoder_lstm()));
  const auto added = [&](const char* key, const std::vector<int64_t>& v, int64_t n, const char* what) {
    VMPC_CHECK(v.empty() || static_cast<int64_t>(v.size()) == n, where, ": ", key, " must be empty (none) or have ", n,
               " entries (one per ", what, "), got ", ListString(v));
    for (int64_t l : v)
      VMPC_CHECK(l == 0 || l == 1, where, ": ", key, " entries must be 0 (none) or 1 (a conv-LSTM added), got ",
                 ListString(v));
  };
  added("model.encoder_added_lstm", o.encoder_added_lstm(), levels, "level of model.encoder_widths");
  added("model.decoder_added_lstm", o.decoder_added_lstm(), levels - 1, "decoder level");
  VMPC_CHECK(static_cast<int64_t>(o.decoder_widths().size()) == levels - 1, where, ": model.decoder_widths must have ",
             levels - 1, " entries (model.encoder_widths' levels - 1), got ", ListString(o.decoder_widths()));
  for (int64_t w : o.decoder_widths())
    VMPC_CHECK(w >= 1 && w <= kMaxWidth, where, ": model.decoder_widths entries must be 1 to ", kMaxWidth,
               " channels, got ", ListString(o.decoder_widths()));
  VMPC_CHECK(o.full_res_head() >= 0 && o.full_res_head() <= kMaxWidth, where,
             ": model.full_res_head must be 0 (none) to ", kMaxWidth, " channels, got ", o.full_res_head());
  VMPC_CHECK(o.full_res_head() == 0 || o.transform() == "flow", where,
             ": model.full_res_head refines the flow transform's heads; set it to 0 with model.transform = '",
             o.transform(), "'");
  VMPC_CHECK(!o.carry_flows() || o.transform() == "flow", where,
             ": model.carry_flows carries the flow transform's flows on; set it to false with model.transform = '",
             o.transform(), "'");
  VMPC_CHECK(o.kernel_size() >= 1 && o.kernel_size() <= 15 && o.kernel_size() % 2 == 1, where,
             ": model.kernel_size must be an odd number from 1 to 15, got ", o.kernel_size());
  VMPC_CHECK(o.num_cameras() >= 1 && o.num_cameras() <= 16, where, ": the model needs 1 to 16 cameras, got ",
             o.num_cameras());
  VMPC_CHECK(o.height() >= 1 && o.width() >= 1 && o.height() % (int64_t{1} << levels) == 0 &&
                 o.width() % (int64_t{1} << levels) == 0,
             where, ": images of ", o.height(), "x", o.width(), " cannot be encoded in ", levels,
             " levels (model.encoder_widths has ", levels, " entries): height and width must be divisible by ",
             int64_t{1} << levels, "; collect at another size or use fewer levels");
  VMPC_CHECK(o.transform() == "flow" || o.transform() == "cdna", where, ": model.transform '", o.transform(),
             "' is not a transform; valid values are: flow, cdna");
  VMPC_CHECK(o.mask_init() == "previous" || o.mask_init() == "uniform", where, ": model.mask_init '", o.mask_init(),
             "' is not a mask initialisation; valid values are: previous, uniform");
  VMPC_CHECK(o.prior() == "fixed" || o.prior() == "learned", where, ": model.prior '", o.prior(),
             "' is not a prior; valid values are: fixed, learned");
  VMPC_CHECK(o.num_flows() >= 1 && o.num_flows() <= 64, where, ": model.num_flows must be 1 to 64, got ",
             o.num_flows());
  VMPC_CHECK(o.num_cdna_kernels() >= 1 && o.num_cdna_kernels() <= 64, where,
             ": model.num_cdna_kernels must be 1 to 64, got ", o.num_cdna_kernels());
  VMPC_CHECK(o.cdna_kernel_size() >= 1 && o.cdna_kernel_size() <= 15 && o.cdna_kernel_size() % 2 == 1, where,
             ": model.cdna_kernel_size must be an odd number from 1 to 15, got ", o.cdna_kernel_size());
  VMPC_CHECK(o.nz() >= 0 && o.nz() <= 1024, where, ": model.nz must be 0 (deterministic) to 1024, got ", o.nz());
  VMPC_CHECK(o.camera_embedding() >= 0 && o.camera_embedding() <= 1024, where,
             ": model.camera_embedding must be 0 to 1024, got ", o.camera_embedding());
  VMPC_CHECK(o.prior_hidden() >= 1 && o.prior_hidden() <= kMaxWidth, where, ": model.prior_hidden must be 1 to ",
             kMaxWidth, ", got ", o.prior_hidden());
}

VideoPredictorImpl::VideoPredictorImpl(const VideoPredictorOptions& o) : options(o) {
  CheckOptions(o, "VideoPredictor");  // the one place the options are validated
  if (!o.shared_views()) {
    // one network per camera; no camera embedding needed
    views = register_module("views", torch::nn::ModuleList());
    for (int64_t v = 0; v < o.num_cameras(); ++v) {
      VideoPredictorOptions one = o;
      one.shared_views(true).num_cameras(1).camera_embedding(0);
      views->push_back(VideoPredictor(one));
    }
    return;
  }
  const auto& enc = o.encoder_widths();
  const auto levels = static_cast<int64_t>(enc.size());
  const int64_t k = o.kernel_size();
  auto conv = [k](int64_t in, int64_t out, int64_t stride) {
    return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, k).stride(stride).padding(k / 2));
  };
  cond_channels_ = 4 + 5 + o.camera_embedding() + o.nz();
  enc_convs = register_module("enc_convs", torch::nn::ModuleList());
  enc_lstms = register_module("enc_lstms", torch::nn::ModuleList());
  int64_t in = o.previous_frame_input() ? 6 : 3;  // the frame fed in [and the one before it]
  for (int64_t i = 0; i < levels; ++i) {
    enc_convs->push_back(conv(in, enc[i], 2));
    // the action, state, camera and latent are tiled into the bottleneck (every level with condition_all_levels)
    const int64_t lstm_in = enc[i] + (i == levels - 1 || o.condition_all_levels() ? cond_channels_ : 0);
    if (o.encoder_lstm()[i])
      enc_lstms->push_back(ConvLstmCell(ConvLstmCellOptions(lstm_in, enc[i]).kernel_size(k).layer_norm(o.layer_norm())));
    else
      enc_lstms->push_back(conv(lstm_in, enc[i], 1));
    in = enc[i];
  }
  dec_convs = register_module("dec_convs", torch::nn::ModuleList());
  int64_t prev = enc.back();
  for (int64_t j = 0; j < levels - 1; ++j) {
    const int64_t skip = enc[levels - 2 - j];
    dec_convs->push_back(conv(prev + skip, o.decoder_widths()[j], 1));
    prev = o.decoder_widths()[j];
  }
  // the added conv-LSTMs: zero scales, so that they add nothing until trained
  auto add_lstm = [&](const std::vector<int64_t>& on, int64_t n, const char* name, const std::vector<int64_t>& width,
                      std::vector<ConvLstmCell>* lstms, std::vector<torch::Tensor>* scales) {
    lstms->resize(static_cast<size_t>(n), ConvLstmCell(nullptr));
    scales->resize(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) {
      if (!HasAddedLstm(on, i)) continue;
      const int64_t c = width[static_cast<size_t>(i)];
      const std::string id = std::string(name) + "_" + std::to_string(i);
      (*lstms)[i] = register_module(id + "_lstm", ConvLstmCell(ConvLstmCellOptions(c, c).kernel_size(k).layer_norm(o.layer_norm())));
      (*scales)[i] = register_parameter(id + "_scale", torch::zeros({c}));
    }
  };
  add_lstm(o.encoder_added_lstm(), levels, "enc_added", enc, &enc_added_, &enc_added_scale_);
  add_lstm(o.decoder_added_lstm(), levels - 1, "dec_added", o.decoder_widths(), &dec_added_, &dec_added_scale_);
  if (o.camera_embedding() > 0)
    camera_embedding = register_module("camera_embedding", torch::nn::Embedding(o.num_cameras(), o.camera_embedding()));
  if (o.transform() == "flow")
    flow_head = register_module("flow_head", conv(prev, 2 * 2 * o.num_flows(), 1));
  else
    cdna_head = register_module("cdna_head", torch::nn::Linear(enc.back(), o.num_cdna_kernels() * o.cdna_kernel_size() * o.cdna_kernel_size()));
  mask_head = register_module("mask_head", conv(prev, num_masks(), 1));
  if (o.full_res_head() > 0) {
    full_res_conv = register_module("full_res_conv", conv(prev + 3, o.full_res_head(), 1));
    full_res_out = register_module("full_res_out", conv(o.full_res_head(), num_masks() + 4 * o.num_flows(), 1));
    torch::NoGradGuard g;  // adds nothing until trained
    full_res_out->weight.zero_();
    full_res_out->bias.zero_();
  }
  if (o.carry_flows()) {
    carry_head = register_module(
        "carry_head", torch::nn::Conv2d(torch::nn::Conv2dOptions(2, 4 * o.num_flows(), 1).bias(false)));
    torch::NoGradGuard g;  // adds nothing until trained
    carry_head->weight.zero_();
  }
  state_head = register_module("state_head", torch::nn::Linear(enc.back(), 5));
  // start as "copy the previous frame": flows 0, state delta 0
  if (flow_head) {
    torch::NoGradGuard g;
    flow_head->weight.mul_(0.01);
    flow_head->bias.zero_();
  }
  {
    torch::NoGradGuard g;
    state_head->weight.mul_(0.01);
    state_head->bias.zero_();
    // and the masks favour the previous frame (training starts at copy-last),
    // or start equal
    mask_head->bias.zero_();
    if (o.mask_init() == "previous") mask_head->bias[num_masks() - 1] = 2.0;
  }
  if (o.nz() > 0) {
    // q(z | x_t, x_t+1): a small strided encoder of the frame pair
    q_convs = register_module("q_convs", torch::nn::ModuleList());
    int64_t qin = 6;
    for (int64_t i = 0; i < std::min<int64_t>(levels, 3); ++i) {
      q_convs->push_back(conv(qin, enc[i], 2));
      qin = enc[i];
    }
    q_head = register_module("q_head", torch::nn::Linear(qin, 2 * o.nz()));
    if (o.prior() == "learned") {
      // p(z | x_<t): the same kind of frame encoder, then an LSTM over time
      p_convs = register_module("p_convs", torch::nn::ModuleList());
      int64_t pin = 3;
      for (int64_t i = 0; i < std::min<int64_t>(levels, 3); ++i) {
        p_convs->push_back(conv(pin, enc[i], 2));
        pin = enc[i];
      }
      p_lstm = register_module("p_lstm", torch::nn::LSTMCell(pin, o.prior_hidden()));
      p_head = register_module("p_head", torch::nn::Linear(o.prior_hidden(), 2 * o.nz()));
      torch::NoGradGuard g;  // starts as N(0, I), the fixed prior
      p_head->weight.mul_(0.01);
      p_head->bias.zero_();
    }
  }
}

int64_t VideoPredictorImpl::num_masks() const {
  if (views) return std::dynamic_pointer_cast<VideoPredictorImpl>(views->ptr(0))->num_masks();
  return (options.transform() == "flow" ? 2 * options.num_flows() : options.num_cdna_kernels()) + 2;
}

torch::Tensor VideoPredictorImpl::Latent(const torch::Tensor& x0, const torch::Tensor& x1, const torch::Tensor& noise,
                                        torch::Tensor* kl, const torch::Tensor& prior_mu, const torch::Tensor& prior_logvar) {
  auto h = torch::cat({x0, x1}, 1);
  for (const auto& m : *q_convs) h = Act(m->as<torch::nn::Conv2d>()->forward(h));
  auto stats = q_head(h.mean({2, 3}));
  auto mu = stats.narrow(1, 0, options.nz()), logvar = stats.narrow(1, options.nz(), options.nz()).clamp(-8, 8);
  if (prior_mu.defined()) {
    // KL(N(mu, e^logvar) || N(mu_p, e^logvar_p))
    *kl = *kl + 0.5 * (prior_logvar - logvar + (logvar.exp() + (mu - prior_mu).pow(2)) / prior_logvar.exp() - 1)
                          .sum(1).mean();
  } else {
    *kl = *kl + 0.5 * (mu.pow(2) + logvar.exp() - 1 - logvar).sum(1).mean();
  }
  return mu + (0.5 * logvar).exp() * noise;  // reparameterised, noise from the seed
}

std::pair<torch::Tensor, torch::Tensor> VideoPredictorImpl::Prior(
    const torch::Tensor& x, std::optional<std::tuple<torch::Tensor, torch::Tensor>>& state) {
  torch::Tensor h = x;
  for (const auto& m : *p_convs) h = Act(m->as<torch::nn::Conv2d>()->forward(h));
  auto hc = state ? p_lstm(h.mean({2, 3}), *state) : p_lstm(h.mean({2, 3}));
  state = hc;
  auto stats = p_head(std::get<0>(hc));
  return {stats.narrow(1, 0, options.nz()), stats.narrow(1, options.nz(), options.nz()).clamp(-8, 8)};
}

RolloutOutput VideoPredictorImpl::ForwardPerCamera(const RolloutInput& in) {
  const auto cams = in.camera.to(torch::kCPU);
  const int64_t N = in.context.size(0);
  TORCH_CHECK(cams.dim() == 1 && cams.size(0) == N, "VideoPredictor: camera must be [N]");
  RolloutOutput out;
  std::vector<RolloutOutput> parts;
  std::vector<torch::Tensor> rows;
  double n_total = 0;
  torch::Tensor kl = torch::zeros({}, in.context.options()), tv = torch::zeros({}, in.context.options());
  for (int64_t v = 0; v < options.num_cameras(); ++v) {
    const auto idx_cpu = (cams == v).nonzero().squeeze(1);
    if (idx_cpu.numel() == 0) continue;
    const auto idx = idx_cpu.to(in.context.device());
    auto pick = [&](const torch::Tensor& t) { return t.defined() ? t.index_select(0, idx) : t; };
    RolloutInput sub = in;
    sub.context = pick(in.context);
    sub.camera = torch::zeros({idx.size(0)}, torch::kLong);
    sub.state = pick(in.state);
    sub.actions = pick(in.actions);
    sub.distributions = pick(in.distributions);
    sub.targets = pick(in.targets);
    sub.target_states = pick(in.target_states);
    sub.seed = in.seed * 1000003ULL + static_cast<std::uint64_t>(v);  // each camera's own draws
    RolloutOutput o = views[v]->as<VideoPredictor>()->forward(sub);
    const double n = static_cast<double>(idx.size(0));
    kl = kl + o.kl * n;
    tv = tv + o.flow_tv * n;
    n_total += n;
    rows.push_back(idx);
    parts.push_back(std::move(o));
  }
  TORCH_CHECK(!parts.empty(), "VideoPredictor: no sequence has a camera index in [0, ", options.num_cameras(), ")");
  TORCH_CHECK(n_total == static_cast<double>(N), "VideoPredictor: camera indices must be in [0, ", options.num_cameras(), ")");
  auto gather = [&](auto field) {
    const torch::Tensor& like = field(parts[0]);
    if (!like.defined()) return torch::Tensor();
    auto sizes = like.sizes().vec();
    sizes[0] = N;
    torch::Tensor all = torch::empty(sizes, like.options());
    for (size_t i = 0; i < parts.size(); ++i) all = all.index_copy(0, rows[i], field(parts[i]));
    return all;
  };
  out.frames = gather([](const RolloutOutput& o) -> const torch::Tensor& { return o.frames; });
  out.states = gather([](const RolloutOutput& o) -> const torch::Tensor& { return o.states; });
  out.masks = gather([](const RolloutOutput& o) -> const torch::Tensor& { return o.masks; });
  out.distributions = gather([](const RolloutOutput& o) -> const torch::Tensor& { return o.distributions; });
  out.kl = kl / n_total;
  out.flow_tv = tv / n_total;
  return out;
}

RolloutOutput VideoPredictorImpl::forward(const RolloutInput& in) {
  if (views) return ForwardPerCamera(in);
  const auto& o = options;
  TORCH_CHECK(in.context.dim() == 5 && in.context.size(1) == 2 && in.context.size(2) == 3 &&
                  in.context.size(3) == o.height() && in.context.size(4) == o.width(),
              "VideoPredictor: context must be [N, 2, 3, ", o.height(), ", ", o.width(), "], got ", in.context.sizes());
  const int64_t N = in.context.size(0), T = in.actions.size(1), H = o.height(), W = o.width();
  TORCH_CHECK(in.actions.dim() == 3 && in.actions.size(0) == N && in.actions.size(2) == 4, "VideoPredictor: actions must be [N, T, 4]");
  TORCH_CHECK(in.state.dim() == 2 && in.state.size(0) == N && in.state.size(1) == 5, "VideoPredictor: state must be [N, 5]");
  const bool train = in.targets.defined();
  const bool has_dist = in.distributions.defined();
  const auto levels = static_cast<int64_t>(o.encoder_widths().size());
  const auto dev = in.context.device();

  // randomness from the seed, drawn on the CPU: equal on every device
  auto gen = at::make_generator<at::CPUGeneratorImpl>(in.seed);
  auto cpu = torch::TensorOptions().dtype(torch::kFloat32);
  torch::Tensor noise = o.nz() > 0 ? at::randn({N, T, o.nz()}, gen, cpu).to(dev) : torch::Tensor();
  torch::Tensor coin = at::rand({N, T}, gen, cpu).to(dev);

  torch::Tensor cam = o.camera_embedding() > 0 ? camera_embedding(in.camera.to(dev)) : torch::zeros({N, 0}, in.context.options());
  std::vector<std::optional<LstmState>> lstm_state(levels), enc_added_state(levels), dec_added_state(levels - 1);
  // h + scale ⊙ (the added conv-LSTM's output), its state carried in `state`
  const auto plus_added = [&in](ConvLstmCell& lstm, const torch::Tensor& scale, const torch::Tensor& h,
                                std::optional<LstmState>& state) {
    if (!lstm) return h;
    state = lstm->forward(h, state, in.fused);
    return h + scale.view({1, -1, 1, 1}) * std::get<0>(*state);
  };
  std::optional<std::tuple<torch::Tensor, torch::Tensor>> prior_state;
  const bool learned_prior = o.nz() > 0 && o.prior() == "learned";
  torch::Tensor kl = torch::zeros({}, in.context.options()), tv = torch::zeros({}, in.context.options());

  const torch::Tensor first = in.context.select(1, 1);  // background: the last real frame
  // the flow transform's per-call constants: the first-frame background with its
  // distributions, and the mask and flow heads' weights as one convolution
  const torch::Tensor first_both = flow_head && has_dist ? torch::cat({first, in.distributions}, 1) : first;
  torch::Tensor head_weight, head_bias, prev_both, cur_both;
  if (flow_head) {
    head_weight = torch::cat({mask_head->weight, flow_head->weight * 2.0}, 0);
    head_bias = torch::cat({mask_head->bias, flow_head->bias * 2.0}, 0);
  }
  torch::Tensor carried;  // model.carry_flows: the motion of the step before, moved along itself
  torch::Tensor x_prev = in.context.select(1, 0), x = x_prev;
  torch::Tensor p_first = in.distributions, p_prev = in.distributions, p = in.distributions;
  torch::Tensor s = in.state;
  std::vector<torch::Tensor> frames, dists, states, masks;

  for (int64_t step = 0; step <= T; ++step) {
    // step 0 absorbs the first context frame with a zero action; step k >= 1
    // consumes action k and predicts frame k
    torch::Tensor a = step == 0 ? torch::zeros({N, 4}, in.actions.options()) : in.actions.select(1, step - 1);
    torch::Tensor z = torch::zeros({N, o.nz()}, in.context.options());
    if (o.nz() > 0 && step > 0) {
      torch::Tensor mu_p, logvar_p;
      if (learned_prior) std::tie(mu_p, logvar_p) = Prior(x, prior_state);  // from the frame fed in now
      if (train) {
        const torch::Tensor now = step == 1 ? in.context.select(1, 1) : in.targets.select(1, step - 2);
        z = Latent(now, in.targets.select(1, step - 1), noise.select(1, step - 1), &kl, mu_p, logvar_p);
      } else {
        z = learned_prior ? mu_p + (0.5 * logvar_p).exp() * noise.select(1, step - 1) : noise.select(1, step - 1);
      }
    }
    // encoder
    std::vector<torch::Tensor> skips;
    torch::Tensor h = o.previous_frame_input() ? torch::cat({x, x_prev}, 1) : x, cond;
    for (int64_t i = 0; i < levels; ++i) {
      h = Act(enc_convs[i]->as<torch::nn::Conv2d>()->forward(h));
      if (i == levels - 1 || o.condition_all_levels()) {
        if (!cond.defined()) cond = torch::cat({a, s, cam, z}, 1).unsqueeze(-1).unsqueeze(-1);
        h = torch::cat({h, cond.expand({N, cond_channels_, h.size(2), h.size(3)})}, 1);
      }
      if (o.encoder_lstm()[i]) {
        auto st = enc_lstms[i]->as<ConvLstmCell>()->forward(h, lstm_state[i], in.fused);
        lstm_state[i] = st;
        h = std::get<0>(st);
      } else {
        h = Act(enc_lstms[i]->as<torch::nn::Conv2d>()->forward(h));
      }
      h = plus_added(enc_added_[i], enc_added_scale_[i], h, enc_added_state[i]);
      skips.push_back(h);
    }
    if (step == 0) {  // the context frame only primes the LSTM states: no decoder, no state head
      x_prev = x;
      x = in.context.select(1, 1);
      continue;
    }
    // decoder back to half resolution
    torch::Tensor d = skips.back();
    for (int64_t j = 0; j < levels - 1; ++j) {
      const auto& skip = skips[levels - 2 - j];
      d = Act(dec_convs[j]->as<torch::nn::Conv2d>()->forward(torch::cat({Up2(d, skip.size(2), skip.size(3)), skip}, 1)));
      d = plus_added(dec_added_[j], dec_added_scale_[j], d, dec_added_state[j]);
    }
    const torch::Tensor bottleneck = skips.back().mean({2, 3});
    const torch::Tensor s_next = s + state_head(bottleneck);

    // transformations of the last two input frames (and their distributions)
    const int64_t M = num_masks();
    torch::Tensor mask, y, pn;
    if (o.transform() == "flow") {
      const int64_t nf = o.num_flows();
      // the mask and flow heads as one convolution and one up-sampling; the flows
      // are predicted at half resolution in half-resolution pixels, and the ×2
      // that makes them full-resolution pixels is folded into the weights (exact)
      const auto head_options = F::Conv2dFuncOptions().bias(head_bias).padding(o.kernel_size() / 2);
      torch::Tensor heads_half = F::conv2d(d, head_weight, head_options);
      if (carry_head) {
        // model.carry_flows: the step before's motion into every flow (zero at step 1)
        if (carried.defined())
          heads_half = heads_half + F::pad(carry_head(carried), F::PadFuncOptions({0, 0, 0, 0, M, 0}));
        carried = CarriedMotion(heads_half, M, nf);
      }
      // y = Σ_c mask_c · candidate_c over the image and its distributions together
      // ([N, 3 + K, H, W]: one sampling call and one accumulation serve both)
      const torch::Tensor cur = cur_both.defined() ? cur_both : has_dist ? torch::cat({x, p}, 1) : x;
      if (!prev_both.defined()) prev_both = has_dist ? torch::cat({x_prev, p_prev}, 1) : x_prev;
      // model.full_res_head: a full-resolution refinement added to the up-sampled
      // heads (flows in full-resolution pixels)
      const torch::Tensor residual =
          full_res_conv ? full_res_out(Act(full_res_conv(torch::cat({Up2(d, H, W), x}, 1)))) : torch::Tensor();
      const bool fused = in.fused && !in.keep_masks &&
                         detail::FusedFlowStepApplies(heads_half, first_both, cur, prev_both, M, nf, residual);
      torch::Tensor yp;
      if (fused) {
        yp = detail::FusedFlowStep(heads_half, first_both, cur, prev_both, M, nf, residual);
        // the flows' total variation at full resolution, from their own up-sampling
        if (train) {
          torch::Tensor flows = Up2(heads_half.narrow(1, M, 4 * nf), H, W);
          if (residual.defined()) flows = flows + residual.narrow(1, M, 4 * nf);
          tv = tv + TotalVariation(flows);
        }
      } else {
        torch::Tensor heads = Up2(heads_half, H, W);
        if (residual.defined()) heads = heads + residual;
        const auto parts = heads.split({M, 4 * nf}, 1);  // split, not narrow: one autograd node
        mask = torch::softmax(parts[0], 1);                // [N, M, H, W]
        const auto flows = parts[1].view({N, 2 * nf, 2, H, W});
        const auto flow_list = flows.unbind(1);
        if (train) tv = tv + TotalVariation(parts[1]);
        // accumulated without stacking the candidates; one split node for the masks
        const auto ms = mask.split(1, 1);
        yp = first_both * ms[M - 2];
        yp.addcmul_(cur, ms[M - 1]);
        // candidate j·nf + f: source j (0 = the current frame, 1 = the one before) moved by flow f
        for (int64_t j = 0; j < 2; ++j)
          for (int64_t f = 0; f < nf; ++f)
            yp.addcmul_(flow::Sample(j == 0 ? cur : prev_both, flow::SamplingGrid(flow_list[j * nf + f])),
                        ms[j * nf + f]);
      }
      prev_both = cur;
      y = has_dist ? yp.narrow(1, 0, 3) : yp;
      if (has_dist) pn = yp.narrow(1, 3, p.size(1));
      // the next step's current frame, its distributions renormalised in place
      // below (not in training: autograd keeps yp, and the truth may go in)
      if (fused && !train && !yp.requires_grad()) cur_both = yp;
    } else {
      mask = torch::softmax(Up2(mask_head(d), H, W), 1);  // [N, M, H, W]
      const auto ms = mask.split(1, 1);
      y = first * ms[M - 2];
      y.addcmul_(x, ms[M - 1]);
      if (has_dist) {
        pn = p_first * ms[M - 2];
        pn.addcmul_(p, ms[M - 1]);
      }
      const int64_t nk = o.num_cdna_kernels(), ks = o.cdna_kernel_size();
      auto kernels = torch::softmax(cdna_head(bottleneck).view({N, nk, ks * ks}), 2).view({N, nk, ks, ks});
      auto moved = ApplyKernels(x, kernels);  // [N, nk, 3, H, W]
      torch::Tensor moved_p = has_dist ? ApplyKernels(p, kernels) : torch::Tensor();
      for (int64_t c = 0; c < nk; ++c) {
        y.addcmul_(moved.select(1, c), ms[c]);
        if (has_dist) pn.addcmul_(moved_p.select(1, c), ms[c]);
      }
    }
    if (in.keep_frames) frames.push_back(y);
    if (in.keep_masks) masks.push_back(mask);
    states.push_back(s_next);
    if (has_dist) {
      pn = flow::Renormalize(pn);
      if (cur_both.defined()) cur_both.narrow(1, 3, pn.size(1)).copy_(pn);  // instead of the next step's cat
      dists.push_back(pn);
      p_prev = p;
      p = pn;
    }

    // what goes in next: the prediction, or (scheduled sampling) the truth
    x_prev = x;
    x = y;
    s = s_next;
    if (train && step < T && in.teacher_forcing > 0) {
      auto use_true = (coin.select(1, step - 1) < in.teacher_forcing).to(y.dtype());
      auto m4 = use_true.view({N, 1, 1, 1});
      x = m4 * in.targets.select(1, step - 1) + (1 - m4) * y;
      if (in.target_states.defined()) {
        auto m2 = use_true.view({N, 1});
        s = m2 * in.target_states.select(1, step - 1) + (1 - m2) * s_next;
      }
    }
  }
  RolloutOutput out;
  if (in.keep_frames) out.frames = torch::stack(frames, 1);
  out.states = torch::stack(states, 1);
  if (in.keep_masks) out.masks = torch::stack(masks, 1);
  if (has_dist) out.distributions = torch::stack(dists, 1);
  out.flow_tv = tv / static_cast<double>(T);
  out.kl = kl;
  return out;
}

double VideoPredictorImpl::MacsPerFrame() const {
  if (views) return std::dynamic_pointer_cast<VideoPredictorImpl>(views->ptr(0))->MacsPerFrame();
  const auto& o = options;
  const double k2 = static_cast<double>(o.kernel_size() * o.kernel_size());
  const auto& enc = o.encoder_widths();
  const auto levels = static_cast<int64_t>(enc.size());
  double macs = 0, in = o.previous_frame_input() ? 6 : 3;
  std::vector<double> px(levels);
  for (int64_t i = 0; i < levels; ++i) {
    px[i] = static_cast<double>(o.height() * o.width()) / std::pow(4.0, i + 1);
    macs += px[i] * in * enc[i] * k2;
    const double lin = enc[i] + (i == levels - 1 || o.condition_all_levels() ? cond_channels_ : 0);
    macs += o.encoder_lstm()[i] ? px[i] * (lin + enc[i]) * 4 * enc[i] * k2 : px[i] * lin * enc[i] * k2;
    if (HasAddedLstm(o.encoder_added_lstm(), i)) macs += px[i] * 2 * enc[i] * 4 * enc[i] * k2;
    in = enc[i];
  }
  double prev = enc.back();
  for (int64_t j = 0; j < levels - 1; ++j) {
    const double p = px[levels - 2 - j];
    macs += p * (prev + enc[levels - 2 - j]) * o.decoder_widths()[j] * k2;
    prev = o.decoder_widths()[j];
    if (HasAddedLstm(o.decoder_added_lstm(), j)) macs += p * 2 * prev * 4 * prev * k2;
  }
  const double half = px[0];
  macs += half * prev * num_masks() * k2;
  if (o.transform() == "flow") macs += half * prev * 4 * o.num_flows() * k2;
  const double full = static_cast<double>(o.height() * o.width());
  if (o.full_res_head() > 0)
    macs += full * o.full_res_head() * ((prev + 3) + num_masks() + 4 * o.num_flows()) * k2;
  // model.carry_flows: the masks' average of the flows, its bilinear move, the 1×1 convolution
  if (o.carry_flows()) macs += half * (2 * 2 * o.num_flows() * 2 + 2 * 4 + 2 * 4 * o.num_flows());
  // compositing and warping: ~4 MACs per bilinear sample, 3 channels per candidate
  macs += full * 3 * num_masks() * (o.transform() == "flow" ? 4 : o.cdna_kernel_size() * o.cdna_kernel_size());
  // the learned prior's frame encoder runs at every predicted frame (the
  // inference network q only in training: not counted)
  if (o.nz() > 0 && o.prior() == "learned") {
    double pin = 3;
    for (int64_t i = 0; i < std::min<int64_t>(levels, 3); ++i) {
      macs += px[i] * pin * enc[i] * k2;
      pin = enc[i];
    }
  }
  return macs;
}

void VideoPredictorImpl::pretty_print(std::ostream& s) const {
  s << "vmpc::VideoPredictor(cameras=" << options.num_cameras() << ", " << options.height() << "x" << options.width()
    << ", transform=" << options.transform() << ", masks=" << num_masks() << ", nz=" << options.nz()
    << ", prior=" << options.prior() << (options.shared_views() ? "" : ", one network per camera") << ")";
}

}  // namespace vmpc::predictor
