#pragma once
/// The registration network of the paper (section on registration; docs/design.md
/// section 5): the two images stacked on channels; 3 convolutions each
/// followed by bilinear down-sampling ×0.5, then 3 convolutions each followed
/// by bilinear up-sampling ×2, stride 1 everywhere, and a convolution to the
/// 2-channel flow (in pixels, x then y).  The authors' widths are
/// 128/256/512 then 256/128/64 (code).
///
/// `skip_connections` (ours, off in the paper's architecture) concatenates
/// each down-sampling convolution's output, before it is down-sampled, to the
/// input of the up-sampling convolution (or the flow head) at the same
/// resolution, U-Net style: without them every flow vector is decoded from the
/// 1/8-resolution bottleneck, which cannot place a 3-pixel object's motion.
///
///   RegistrationNet net(RegistrationNetOptions().down_widths({16, 32, 64}).up_widths({32, 16, 16}));
///   auto flow = net->forward(a, b);   // warp(a, flow) ≈ b
#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/pimpl.h>

#include <string>
#include <vector>

#include "vmpc/config/fields.h"

namespace vmpc::registration {

struct RegistrationNetOptions {
  TORCH_ARG(std::vector<int64_t>, down_widths) = std::vector<int64_t>{128, 256, 512};
  TORCH_ARG(std::vector<int64_t>, up_widths) = std::vector<int64_t>{256, 128, 64};
  TORCH_ARG(int64_t, kernel_size) = 3;
  TORCH_ARG(bool, skip_connections) = false;
};

/// The fields, once (vmpc/config/fields.h): the training config's [model]
/// table and the run folder's registration.toml.
template <class V>
void VisitFields(V& v, RegistrationNetOptions& o) {
  v("model.down_widths", o.down_widths());
  v("model.up_widths", o.up_widths());
  v("model.kernel_size", o.kernel_size());
  v("model.skip_connections", o.skip_connections(), kAddedLater);  // older run folders: the paper's net
}

class RegistrationNetImpl : public torch::nn::Module {
 public:
  explicit RegistrationNetImpl(const RegistrationNetOptions& options = {});
  /// a, b [M, 3, H, W] (H, W divisible by 8) -> F [M, 2, H, W] with warp(a, F) ≈ b.
  torch::Tensor forward(const torch::Tensor& a, const torch::Tensor& b);
  void pretty_print(std::ostream& stream) const override;
  /// Multiply-accumulates of one registration at H×W.
  double Macs(int64_t H, int64_t W) const;

  RegistrationNetOptions options;
  torch::nn::ModuleList down{nullptr}, up{nullptr};
  torch::nn::Conv2d head{nullptr};
};
TORCH_MODULE(RegistrationNet);

/// Checks options read from a config or a run folder before a network is
/// built from them: "<where>: model.down_widths must have 3 entries ...".
/// @throws vmpc::Error naming `where` and the first key that is out of range.
void CheckOptions(const RegistrationNetOptions& options, const std::string& where);

/// Warm start: copies the weights of `from` into `to`.  Parameters of equal
/// shape are copied; a convolution of `to` with more input channels than
/// `from`'s (skip connections: the concatenated features come after the
/// layer's own) gets `from`'s weights in its leading input channels and zeros
/// in the others, so that `to` computes what `from` computes until it trains.
/// @throws vmpc::Error naming the parameter whose shapes allow neither.
void WarmStart(RegistrationNetImpl& to, const RegistrationNetImpl& from);

}  // namespace vmpc::registration
