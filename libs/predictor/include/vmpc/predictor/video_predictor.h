#pragma once
/// The action-conditioned stochastic video predictor (docs/design.md section 4; SAVP
/// style).  A conv-LSTM encoder–decoder predicts, per step, transformations
/// of past frames — per-pixel flows of the last two frames (or CDNA kernels)
/// plus the first and the previous frame as backgrounds — and softmax masks
/// that composite them.  Pixel distributions are moved with exactly the same
/// transformations and masks and renormalised after every step.
///
///   VideoPredictor net(VideoPredictorOptions(2, 48, 64).encoder_widths({8, 16, 32}));
///   auto out = net->forward(input);       // RolloutInput below
///
/// Cameras share the weights (each camera is its own sequence in the batch,
/// with a learned camera embedding fed in like the action), or, with
/// shared_views(false), each camera has a network of its own.
#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/embedding.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/rnn.h>
#include <torch/nn/pimpl.h>

#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "vmpc/config/fields.h"
#include "vmpc/predictor/conv_lstm.h"

namespace vmpc::predictor {

struct VideoPredictorOptions {
  VideoPredictorOptions(int64_t num_cameras, int64_t height, int64_t width)
      : num_cameras_(num_cameras), height_(height), width_(width) {}
  TORCH_ARG(int64_t, num_cameras);
  TORCH_ARG(int64_t, height);
  TORCH_ARG(int64_t, width);
  /// One level per entry, each halving the resolution (48×64 -> 24×32, 12×16, 6×8).
  TORCH_ARG(std::vector<int64_t>, encoder_widths) = std::vector<int64_t>{8, 16, 32};
  /// 1 = a conv-LSTM at that encoder level, 0 = a plain convolution.
  TORCH_ARG(std::vector<int64_t>, encoder_lstm) = std::vector<int64_t>{0, 1, 1};
  /// One entry per decoder level (levels - 1), back up to half resolution.
  TORCH_ARG(std::vector<int64_t>, decoder_widths) = std::vector<int64_t>{16, 8};
  /// 1 = a conv-LSTM added to that encoder level's output through a
  /// per-channel scale that starts at zero (docs/design.md, "Growing the
  /// predictor"); empty = none.  One entry per level.
  TORCH_ARG(std::vector<int64_t>, encoder_added_lstm) = std::vector<int64_t>{};
  /// The same after each decoder level's convolution; one entry per decoder level.
  TORCH_ARG(std::vector<int64_t>, decoder_added_lstm) = std::vector<int64_t>{};
  /// Channels of a full-resolution refinement of the mask and flow heads
  /// (flow transform; 0 = none): a convolution over the up-sampled decoder
  /// output and the frame fed in, then one to the heads that starts at zero
  /// and is added to the up-sampled half-resolution heads (docs/design.md,
  /// "Growing the predictor").
  TORCH_ARG(int64_t, full_res_head) = 0;
  /// false: the action, state, camera embedding and latent are tiled into the
  /// bottleneck only; true: into every encoder level's input as well, so that
  /// the fine levels see what the arm is told to do where the contact is
  /// (docs/design.md, "Growing the predictor": their weights start at zero).
  TORCH_ARG(bool, condition_all_levels) = false;
  /// false: the encoder reads the frame fed in; true: that frame and the one
  /// fed in a step before, side by side (6 channels), so that the finest level
  /// sees the last motion (docs/design.md, "Growing the predictor": their
  /// weights start at zero).
  TORCH_ARG(bool, previous_frame_input) = false;
  /// false: each step predicts its flows afresh; true (flow transform): the
  /// motion the step before predicted — its flows averaged under its masks,
  /// per step, moved along itself — goes into every flow through a 1×1
  /// convolution that starts at zero, so that a pushed object can keep moving
  /// without the network re-deriving its motion (docs/design.md, "Growing the
  /// predictor").
  TORCH_ARG(bool, carry_flows) = false;
  TORCH_ARG(int64_t, kernel_size) = 3;
  TORCH_ARG(bool, layer_norm) = true;
  /// "flow" (per-pixel flows of the last 2 frames) or "cdna" (normalised kernels).
  TORCH_ARG(std::string, transform) = "flow";
  TORCH_ARG(int64_t, num_flows) = 4;          ///< per source frame
  TORCH_ARG(int64_t, num_cdna_kernels) = 4;
  TORCH_ARG(int64_t, cdna_kernel_size) = 5;
  /// The masks at initialisation: "previous" (the previous-frame mask
  /// favoured, so that training starts at copy-last) or "uniform" (every
  /// candidate equal, as SAVP; the transformed candidates get their share of
  /// the gradient from the first step).  Initialisation only: not saved.
  TORCH_ARG(std::string, mask_init) = "previous";
  TORCH_ARG(int64_t, nz) = 8;                 ///< latent size; 0 = deterministic
  /// p(z_t): "fixed" N(0, I), or "learned" — an LSTM over the frames fed in
  /// (SVG-LP, Denton & Fergus 2018) that the KL pulls q towards and that z
  /// is drawn from at test time.
  TORCH_ARG(std::string, prior) = "fixed";
  TORCH_ARG(int64_t, prior_hidden) = 32;      ///< the learned prior's LSTM width
  TORCH_ARG(int64_t, camera_embedding) = 4;
  /// true: one network for every camera, told apart by the camera embedding;
  /// false: one network per camera (each with num_cameras = 1).
  TORCH_ARG(bool, shared_views) = true;
};

/// The fields, once (vmpc/config/fields.h): the training config's [model]
/// table and the run folder's predictor.toml.
template <class V>
void VisitFields(V& v, VideoPredictorOptions& o) {
  v("model.num_cameras", o.num_cameras(), kFromData);
  v("model.height", o.height(), kFromData);
  v("model.width", o.width(), kFromData);
  v("model.encoder_widths", o.encoder_widths());
  v("model.encoder_lstm", o.encoder_lstm());
  v("model.decoder_widths", o.decoder_widths());
  v("model.encoder_added_lstm", o.encoder_added_lstm(), kAddedLater);
  v("model.decoder_added_lstm", o.decoder_added_lstm(), kAddedLater);
  v("model.full_res_head", o.full_res_head(), kAddedLater);
  v("model.condition_all_levels", o.condition_all_levels(), kAddedLater);
  v("model.previous_frame_input", o.previous_frame_input(), kAddedLater);
  v("model.carry_flows", o.carry_flows(), kAddedLater);
  v("model.kernel_size", o.kernel_size());
  v("model.layer_norm", o.layer_norm());
  v("model.transform", o.transform());
  v("model.num_flows", o.num_flows());
  v("model.num_cdna_kernels", o.num_cdna_kernels());
  v("model.cdna_kernel_size", o.cdna_kernel_size());
  v("model.mask_init", o.mask_init(), kNotSaved);
  v("model.nz", o.nz());
  v("model.prior", o.prior(), kAddedLater);
  v("model.prior_hidden", o.prior_hidden(), kAddedLater);
  v("model.camera_embedding", o.camera_embedding());
  v("model.shared_views", o.shared_views(), kAddedLater);
}

/// Whether `on` (model.encoder_added_lstm or decoder_added_lstm; empty = none)
/// adds a conv-LSTM at `level`.
inline bool HasAddedLstm(const std::vector<int64_t>& on, int64_t level) {
  return !on.empty() && on[static_cast<size_t>(level)] != 0;
}

/// Checks options read from a config or a run folder before a network is
/// built from them, in the config's words: "<where>: model.kernel_size must be
/// an odd number from 1 to 15, got 4".  The constructor's own checks are for
/// programs; this one is for users' files.
/// @throws vmpc::Error naming `where` and the first key that is out of range.
void CheckOptions(const VideoPredictorOptions& options, const std::string& where);

struct RolloutInput {
  torch::Tensor context;        ///< [N, 2, 3, H, W]
  torch::Tensor camera;         ///< [N] int64 camera index
  torch::Tensor state;          ///< [N, 5], normalised, at the last context frame
  torch::Tensor actions;        ///< [N, T, 4], normalised
  torch::Tensor distributions;  ///< [N, K, H, W] or undefined
  // training
  torch::Tensor targets;        ///< [N, T, 3, H, W] the true future (posterior z, teacher forcing)
  torch::Tensor target_states;  ///< [N, T, 5]
  double teacher_forcing = 0;   ///< probability of feeding the true frame back
  bool keep_masks = true;       ///< false: RolloutOutput::masks stays undefined (planning does not need them)
  bool keep_frames = true;      ///< false: RolloutOutput::frames stays undefined (the planner's cost reads distributions)
  /// The flow transform's per-pixel chain in one pass where it applies (CPU,
  /// float32, no masks kept, a CPU with AVX2), forward and backward: the same
  /// numbers as ATen's kernels (bit for bit where ATen runs its AVX2 kernels;
  /// gradients within float rounding); false keeps ATen's kernels everywhere.
  bool fused = true;
  /// Latent noise [N, T, nz] (test time, prior) and teacher-forcing draws
  /// [N, T] come from this seed, on the CPU, so results do not depend on the device.
  std::uint64_t seed = 0;
};

struct RolloutOutput {
  torch::Tensor frames;         ///< [N, T, 3, H, W] (undefined unless keep_frames)
  torch::Tensor distributions;  ///< [N, T, K, H, W] (undefined without input distributions)
  torch::Tensor states;         ///< [N, T, 5]
  torch::Tensor masks;          ///< [N, T, M, H, W] (undefined unless keep_masks)
  torch::Tensor flow_tv;        ///< scalar: mean total variation of the flows (0 without targets: a training term)
  torch::Tensor kl;             ///< scalar: KL(q || p) per sequence (0 without targets or nz)
};

class VideoPredictorImpl : public torch::nn::Module {
 public:
  explicit VideoPredictorImpl(const VideoPredictorOptions& options);
  RolloutOutput forward(const RolloutInput& input);
  void pretty_print(std::ostream& stream) const override;
  /// Number of masks M (transformed candidates + 2 backgrounds).
  int64_t num_masks() const;
  /// Multiply-accumulates of one predicted frame of one camera, from the layer shapes.
  double MacsPerFrame() const;

  VideoPredictorOptions options;

 private:
  torch::Tensor Latent(const torch::Tensor& x0, const torch::Tensor& x1, const torch::Tensor& noise, torch::Tensor* kl,
                       const torch::Tensor& prior_mu, const torch::Tensor& prior_logvar);
  /// The learned prior's (mu, logvar) from the frame fed in at this step.
  std::pair<torch::Tensor, torch::Tensor> Prior(const torch::Tensor& x,
                                                std::optional<std::tuple<torch::Tensor, torch::Tensor>>& state);
  RolloutOutput ForwardPerCamera(const RolloutInput& input);

  torch::nn::ModuleList enc_convs{nullptr}, enc_lstms{nullptr}, dec_convs{nullptr};
  torch::nn::Embedding camera_embedding{nullptr};
  torch::nn::Conv2d flow_head{nullptr}, mask_head{nullptr};
  /// model.full_res_head: the refinement's hidden convolution and its output (zero at construction)
  torch::nn::Conv2d full_res_conv{nullptr}, full_res_out{nullptr};
  /// model.carry_flows: the step before's motion into the flows (zero at construction)
  torch::nn::Conv2d carry_head{nullptr};
  torch::nn::Linear cdna_head{nullptr}, state_head{nullptr};
  torch::nn::ModuleList q_convs{nullptr}, p_convs{nullptr};
  torch::nn::Linear q_head{nullptr}, p_head{nullptr};
  torch::nn::LSTMCell p_lstm{nullptr};
  torch::nn::ModuleList views{nullptr};  ///< shared_views(false): one VideoPredictor per camera
  int64_t cond_channels_ = 0;
  /// The added conv-LSTMs and their scales, per encoder and decoder level
  /// (undefined where a level has none): level output h becomes h + scale ⊙ lstm(h).
  std::vector<ConvLstmCell> enc_added_, dec_added_;
  std::vector<torch::Tensor> enc_added_scale_, dec_added_scale_;
};
TORCH_MODULE(VideoPredictor);

}  // namespace vmpc::predictor
