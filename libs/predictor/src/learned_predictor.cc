#include "vmpc/predictor/learned_predictor.h"

#include <torch/torch.h>

#include <filesystem>
#include <sstream>

#include "vmpc/config/config_reader.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/text.h"

namespace vmpc::predictor {
namespace fs = std::filesystem;

void ValidatePredictorInput(const PredictorInput& in, int V, int H, int W) {
  VMPC_CHECK(in.context.defined() && in.context.dim() == 6 && in.context.size(1) == 2 && in.context.size(2) == V &&
                 in.context.size(3) == 3 && in.context.size(4) == H && in.context.size(5) == W,
             "predictor context must be [B, 2, ", V, ", 3, ", H, ", ", W, "], got ",
             in.context.defined() ? in.context.sizes() : at::IntArrayRef{});
  const int64_t B = in.context.size(0);
  VMPC_CHECK(in.state.defined() && in.state.dim() == 2 && in.state.size(0) == B && in.state.size(1) == 5,
             "predictor state must be [", B, ", 5]");
  VMPC_CHECK(in.actions.defined() && in.actions.dim() == 3 && in.actions.size(0) == B && in.actions.size(2) == 4 &&
                 in.actions.size(1) >= 1,
             "predictor actions must be [", B, ", T, 4]");
  if (in.distributions.defined())
    VMPC_CHECK(in.distributions.dim() == 5 && in.distributions.size(0) == B && in.distributions.size(1) == V &&
                   in.distributions.size(3) == H && in.distributions.size(4) == W,
               "predictor distributions must be [", B, ", ", V, ", K, ", H, ", ", W, "], got ", in.distributions.sizes());
}

namespace {


torch::Tensor Vec(const double* v, int n, const torch::Tensor& like) {
  return torch::tensor(std::vector<double>(v, v + n), like.options().dtype(torch::kFloat64)).to(like.options());
}

}  // namespace

torch::Tensor NormalizeActions(const torch::Tensor& a, const dataset::NormStats& s) {
  return (a - Vec(s.action_mean.data(), 4, a)) / Vec(s.action_std.data(), 4, a);
}
torch::Tensor NormalizeStates(const torch::Tensor& x, const dataset::NormStats& s) {
  return (x - Vec(s.state_mean.data(), 5, x)) / Vec(s.state_std.data(), 5, x);
}
torch::Tensor DenormalizeStates(const torch::Tensor& x, const dataset::NormStats& s) {
  return x * Vec(s.state_std.data(), 5, x) + Vec(s.state_mean.data(), 5, x);
}

std::string PredictorRunToml(const VideoPredictorOptions& o, const PredictorRunInfo& info) {
  std::ostringstream t;
  t.precision(17);
  t << "# vmpc video predictor run: what deploy needs besides model.pt\n[model]\n"
    << "num_cameras = " << o.num_cameras() << "\nheight = " << o.height() << "\nwidth = " << o.width()
    << "\nencoder_widths = " << ListString(o.encoder_widths()) << "\nencoder_lstm = " << ListString(o.encoder_lstm())
    << "\ndecoder_widths = " << ListString(o.decoder_widths()) << "\nkernel_size = " << o.kernel_size()
    << "\nlayer_norm = " << (o.layer_norm() ? "true" : "false") << "\ntransform = \"" << o.transform() << "\""
    << "\nnum_flows = " << o.num_flows() << "\nnum_cdna_kernels = " << o.num_cdna_kernels()
    << "\ncdna_kernel_size = " << o.cdna_kernel_size() << "\nnz = " << o.nz() << "\nprior = \"" << o.prior() << "\""
    << "\nprior_hidden = " << o.prior_hidden() << "\ncamera_embedding = " << o.camera_embedding()
    << "\nshared_views = " << (o.shared_views() ? "true" : "false") << "\n\n[data]\ncamera_names = [";
  for (size_t i = 0; i < info.camera_names.size(); ++i) t << (i ? ", " : "") << '"' << info.camera_names[i] << '"';
  t << "]\nimage_height = " << info.image_height << "\nimage_width = " << info.image_width
    << "\naction_low = " << ListString(info.action_low) << "\naction_high = " << ListString(info.action_high) << "\n\n[normalization]\n"
    << "action_mean = " << ListString(info.stats.action_mean) << "\naction_std = " << ListString(info.stats.action_std)
    << "\nstate_mean = " << ListString(info.stats.state_mean) << "\nstate_std = " << ListString(info.stats.state_std) << "\n";
  return t.str();
}

void ParsePredictorRunToml(const std::string& path, VideoPredictorOptions* o, PredictorRunInfo* info) {
  auto cfg = ConfigReader::FromFile(path);
  *o = VideoPredictorOptions(cfg.Require<std::int64_t>("model.num_cameras"), cfg.Require<std::int64_t>("model.height"),
                             cfg.Require<std::int64_t>("model.width"));
  o->encoder_widths(cfg.Require<std::vector<std::int64_t>>("model.encoder_widths"));
  o->encoder_lstm(cfg.Require<std::vector<std::int64_t>>("model.encoder_lstm"));
  o->decoder_widths(cfg.Require<std::vector<std::int64_t>>("model.decoder_widths"));
  o->kernel_size(cfg.Require<std::int64_t>("model.kernel_size"));
  o->layer_norm(cfg.Require<bool>("model.layer_norm"));
  o->transform(cfg.Require<std::string>("model.transform"));
  o->num_flows(cfg.Require<std::int64_t>("model.num_flows"));
  o->num_cdna_kernels(cfg.Require<std::int64_t>("model.num_cdna_kernels"));
  o->cdna_kernel_size(cfg.Require<std::int64_t>("model.cdna_kernel_size"));
  o->nz(cfg.Require<std::int64_t>("model.nz"));
  o->camera_embedding(cfg.Require<std::int64_t>("model.camera_embedding"));
  // added later: run folders written before have the fixed prior and one shared network
  o->prior(cfg.Get<std::string>("model.prior", "fixed"));
  o->prior_hidden(cfg.Get<std::int64_t>("model.prior_hidden", o->prior_hidden()));
  o->shared_views(cfg.Get("model.shared_views", true));
  info->camera_names = cfg.Require<std::vector<std::string>>("data.camera_names");
  info->image_height = cfg.Require<int>("data.image_height");
  info->image_width = cfg.Require<int>("data.image_width");
  auto get = [&](const std::string& key, double* out, size_t n) {
    const auto v = cfg.Require<std::vector<double>>(key);
    VMPC_CHECK(v.size() == n, path, ": key '", key, "' must have ", n, " values, got ", v.size());
    std::copy(v.begin(), v.end(), out);
  };
  double lo[4], hi[4];
  get("data.action_low", lo, 4);
  get("data.action_high", hi, 4);
  for (int k = 0; k < 4; ++k) {
    info->action_low[k] = static_cast<float>(lo[k]);
    info->action_high[k] = static_cast<float>(hi[k]);
  }
  get("normalization.action_mean", info->stats.action_mean.data(), 4);
  get("normalization.action_std", info->stats.action_std.data(), 4);
  get("normalization.state_mean", info->stats.state_mean.data(), 5);
  get("normalization.state_std", info->stats.state_std.data(), 5);
  cfg.CheckAllUsed();
  CheckOptions(*o, path);
  VMPC_CHECK(o->height() == info->image_height && o->width() == info->image_width, path, ": [model] is ", o->height(),
             "x", o->width(), " but [data] says the images are ", info->image_height, "x", info->image_width,
             "; the run folder is inconsistent (retrain, or restore its predictor.toml)");
  VMPC_CHECK(o->num_cameras() == static_cast<int64_t>(info->camera_names.size()), path, ": [model] num_cameras is ",
             o->num_cameras(), " but [data] camera_names lists ", info->camera_names.size(),
             "; the run folder is inconsistent (retrain, or restore its predictor.toml)");
}

LearnedPredictor::LearnedPredictor(VideoPredictor net, PredictorRunInfo info, torch::Device device)
    : net_(std::move(net)), info_(std::move(info)), device_(device) {
  VMPC_CHECK(static_cast<int64_t>(info_.camera_names.size()) == net_->options.num_cameras(),
             "predictor run: ", info_.camera_names.size(), " camera names for a model of ", net_->options.num_cameras(),
             " cameras");
  net_->to(device_);
  net_->eval();
}

void LearnedPredictor::Save(const std::string& dir, VideoPredictor& net, const PredictorRunInfo& info) {
  MakeDirs(dir);
  AtomicFile model((fs::path(dir) / "model.pt").string());
  torch::save(net, model.temp_path());
  model.Commit();
  WriteTextFile((fs::path(dir) / "predictor.toml").string(), PredictorRunToml(net->options, info));
}

std::unique_ptr<LearnedPredictor> LearnedPredictor::Load(const std::string& dir, torch::Device device) {
  const std::string toml = (fs::path(dir) / "predictor.toml").string(), model = (fs::path(dir) / "model.pt").string();
  VMPC_CHECK(fs::exists(toml) && fs::exists(model), dir, " is not a predictor run folder (needs model.pt and predictor.toml; "
                                                         "train one with `vmpc train-predictor`)");
  VideoPredictorOptions options(1, 8, 8);
  PredictorRunInfo info;
  ParsePredictorRunToml(toml, &options, &info);
  VideoPredictor net(options);
  try {
    torch::load(net, model);
  } catch (const c10::Error& e) {
    Fail(model, ": cannot load the weights (", e.what_without_backtrace(), "); does it match ", toml, "?");
  }
  return std::make_unique<LearnedPredictor>(net, info, device);
}

PredictorOutput LearnedPredictor::Predict(const PredictorInput& in) {
  const int V = static_cast<int>(info_.camera_names.size()), H = info_.image_height, W = info_.image_width;
  ValidatePredictorInput(in, V, H, W);
  torch::NoGradGuard no_grad;
  const int64_t B = in.context.size(0), T = in.actions.size(1);
  // cameras become sequences of their own: [B, V] -> N = B·V
  RolloutInput r;
  r.context = in.context.to(device_).permute({0, 2, 1, 3, 4, 5}).reshape({B * V, 2, 3, H, W});
  r.camera = torch::arange(V, torch::kLong).repeat({B});
  auto state = NormalizeStates(in.state.to(device_, torch::kFloat32), info_.stats);
  r.state = state.unsqueeze(1).expand({B, V, 5}).reshape({B * V, 5});
  auto actions = NormalizeActions(in.actions.to(device_, torch::kFloat32), info_.stats);
  r.actions = actions.unsqueeze(1).expand({B, V, T, 4}).reshape({B * V, T, 4});
  if (in.distributions.defined()) {
    const int64_t K = in.distributions.size(2);
    r.distributions = in.distributions.to(device_, torch::kFloat32).reshape({B * V, K, H, W});
  }
  r.seed = in.seed;
  r.keep_masks = false;  // not part of the interface's output
  RolloutOutput o = net_->forward(r);
  PredictorOutput out;
  out.frames = o.frames.view({B, V, T, 3, H, W}).transpose(1, 2).clamp(0, 1);
  if (o.distributions.defined()) {
    const int64_t K = o.distributions.size(2);
    out.distributions = o.distributions.view({B, V, T, K, H, W}).transpose(1, 2);
  }
  // one state per sample: the cameras' estimates, averaged
  out.states = DenormalizeStates(o.states.view({B, V, T, 5}).mean(1), info_.stats);
  return out;
}

}  // namespace vmpc::predictor
