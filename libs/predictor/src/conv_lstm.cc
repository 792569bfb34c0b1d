#include "vmpc/predictor/conv_lstm.h"

#include <torch/torch.h>

#include "lstm_gates.h"

namespace vmpc::predictor {

ConvLstmCellImpl::ConvLstmCellImpl(const ConvLstmCellOptions& o) : options(o) {
  TORCH_CHECK(o.in_channels() > 0 && o.hidden_channels() > 0, "ConvLstmCell: channels must be > 0");
  TORCH_CHECK(o.kernel_size() % 2 == 1, "ConvLstmCell: kernel_size must be odd, got ", o.kernel_size());
  gates = register_module(
      "gates", torch::nn::Conv2d(torch::nn::Conv2dOptions(o.in_channels() + o.hidden_channels(), 4 * o.hidden_channels(),
                                                          o.kernel_size())
                                     .padding(o.kernel_size() / 2)));
  if (o.layer_norm()) norm = register_module("norm", torch::nn::GroupNorm(1, 4 * o.hidden_channels()));
}

LstmState ConvLstmCellImpl::forward(const torch::Tensor& x, const std::optional<LstmState>& state, bool fused) {
  const int64_t hidden = options.hidden_channels();
  torch::Tensor h, c;
  if (state) {
    std::tie(h, c) = *state;
  } else {
    h = torch::zeros({x.size(0), hidden, x.size(2), x.size(3)}, x.options());
    c = torch::zeros_like(h);
  }
  auto g = gates(torch::cat({x, h}, 1));
  // the planner's network (channels-last, no gradient): the chain in one pass
  const bool affine = norm && norm->options.num_groups() == 1 && norm->options.affine();
  if (fused && (!options.layer_norm() || affine))
    if (auto one_pass = detail::FusedLstmGates(g, state ? &c : nullptr, affine ? &norm->weight : nullptr,
                                               affine ? &norm->bias : nullptr, affine ? norm->options.eps() : 0.0,
                                               hidden))
      return {one_pass->first, one_pass->second};
  if (options.layer_norm()) g = norm(g);
  auto chunks = g.chunk(4, 1);
  auto i = torch::sigmoid(chunks[0]), f = torch::sigmoid(chunks[1] + 1.0), o = torch::sigmoid(chunks[2]);
  auto u = torch::tanh(chunks[3]);
  c = f * c + i * u;
  h = o * torch::tanh(c);
  return {h, c};
}

void ConvLstmCellImpl::pretty_print(std::ostream& s) const {
  s << "vmpc::ConvLstmCell(" << options.in_channels() << ", " << options.hidden_channels()
    << ", kernel_size=" << options.kernel_size() << (options.layer_norm() ? ", layer_norm" : "") << ")";
}

}  // namespace vmpc::predictor
