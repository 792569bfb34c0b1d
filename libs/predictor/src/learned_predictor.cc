#include "vmpc/predictor/learned_predictor.h"

#include <torch/torch.h>

#include "vmpc/config/fields.h"
#include "vmpc/core/error.h"
#include "vmpc/run_folder/run_folder.h"

namespace vmpc::predictor {
namespace {
const RunFolder kRunFolder{"predictor"};  // model.pt + predictor.toml
}  // namespace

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
  return "# vmpc video predictor run: what deploy needs besides model.pt\n" + FieldsToml(o) + "\n" + FieldsToml(info);
}

void ParsePredictorRunToml(const std::string& path, VideoPredictorOptions* o, PredictorRunInfo* info) {
  auto cfg = ConfigReader::FromFile(path);
  *o = VideoPredictorOptions(1, 8, 8);  // the defaults of the keys added later
  *info = PredictorRunInfo();
  ReadFields(cfg, *o, FieldUse::kRunFolder);
  ReadFields(cfg, *info, FieldUse::kRunFolder);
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
  // on the CPU the convolution weights channels-last: oneDNN's own layout, so that
  // every convolution's output stays in it and no call reorders (docs/design.md,
  // "Speed"); the values are unchanged
  if (device_.is_cpu()) {
    torch::NoGradGuard g;
    for (auto& p : net_->parameters())
      if (p.dim() == 4) p.set_data(p.contiguous(torch::MemoryFormat::ChannelsLast));
  }
}

void LearnedPredictor::Save(const std::string& dir, VideoPredictor& net, const PredictorRunInfo& info) {
  kRunFolder.Save(dir, *net, PredictorRunToml(net->options, info));
}

std::unique_ptr<LearnedPredictor> LearnedPredictor::Load(const std::string& dir, torch::Device device) {
  VideoPredictorOptions options(1, 8, 8);
  PredictorRunInfo info;
  ParsePredictorRunToml(kRunFolder.RequireFiles(dir), &options, &info);
  VideoPredictor net(options);
  kRunFolder.LoadWeights(dir, *net);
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
  r.keep_frames = in.want_frames;
  RolloutOutput o = net_->forward(r);
  PredictorOutput out;
  if (o.frames.defined()) out.frames = o.frames.view({B, V, T, 3, H, W}).transpose(1, 2).clamp(0, 1);
  if (o.distributions.defined()) {
    const int64_t K = o.distributions.size(2);
    out.distributions = o.distributions.view({B, V, T, K, H, W}).transpose(1, 2);
  }
  // one state per sample: the cameras' estimates, averaged
  out.states = DenormalizeStates(o.states.view({B, V, T, 5}).mean(1), info_.stats);
  return out;
}

}  // namespace vmpc::predictor
