#pragma once
/// A convolutional LSTM cell (Shi et al. 2015) with optional layer norm on
/// the gates, written the way LibTorch writes its modules.
///
///   ConvLstmCell cell(ConvLstmCellOptions(16, 32).kernel_size(5));
///   auto [h, c] = cell->forward(x, {});     // zero state on the first call
#include <torch/nn/module.h>
#include <torch/nn/modules/container/any.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/normalization.h>
#include <torch/nn/pimpl.h>

#include <optional>
#include <tuple>

namespace vmpc::predictor {

struct ConvLstmCellOptions {
  ConvLstmCellOptions(int64_t in_channels, int64_t hidden_channels)
      : in_channels_(in_channels), hidden_channels_(hidden_channels) {}
  TORCH_ARG(int64_t, in_channels);
  TORCH_ARG(int64_t, hidden_channels);
  TORCH_ARG(int64_t, kernel_size) = 3;
  TORCH_ARG(bool, layer_norm) = true;
};

using LstmState = std::tuple<torch::Tensor, torch::Tensor>;  // (h, c)

class ConvLstmCellImpl : public torch::nn::Module {
 public:
  explicit ConvLstmCellImpl(const ConvLstmCellOptions& options);
  /// x [N, in, H, W]; state (h, c) [N, hidden, H, W] or nullopt for zeros.
  /// fused: the gate chain in one pass where it applies (no gradient wanted,
  /// channels-last; docs/design.md, "Speed"); false keeps ATen's kernels.
  LstmState forward(const torch::Tensor& x, const std::optional<LstmState>& state, bool fused = true);
  void pretty_print(std::ostream& stream) const override;

  ConvLstmCellOptions options;
  torch::nn::Conv2d gates{nullptr};
  torch::nn::GroupNorm norm{nullptr};
};
TORCH_MODULE(ConvLstmCell);

}  // namespace vmpc::predictor
