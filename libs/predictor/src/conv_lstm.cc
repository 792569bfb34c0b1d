#include "vmpc/predictor/conv_lstm.h"

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include "flow_step.h"
#include "lstm_gates.h"
#include "lstm_gates_kernel.h"

namespace vmpc::predictor {
namespace detail {

std::optional<std::pair<at::Tensor, at::Tensor>> FusedLstmGates(const at::Tensor& g, const at::Tensor* c,
                                                                const at::Tensor* gamma, const at::Tensor* beta,
                                                                double eps, int64_t hidden) {
#ifdef VMPC_FUSED_FLOW_STEP
  auto plain_float = [](const at::Tensor& t) { return !t.requires_grad() && t.device().is_cpu() && t.scalar_type() == at::kFloat; };
  if (!FusedFlowStepAvailable() || hidden % 8 != 0 || !plain_float(g) || g.dim() != 4 || g.size(1) != 4 * hidden ||
      !g.is_contiguous(at::MemoryFormat::ChannelsLast))
    return std::nullopt;
  if (c && (!plain_float(*c) || c->sizes() != at::IntArrayRef({g.size(0), hidden, g.size(2), g.size(3)})))
    return std::nullopt;
  // the layer norm's parameters require a gradient, which only grad mode would compute
  for (const at::Tensor* t : {gamma, beta})
    if (t && ((t->requires_grad() && at::GradMode::is_enabled()) || !t->device().is_cpu() ||
              t->scalar_type() != at::kFloat || t->numel() != 4 * hidden))
      return std::nullopt;
  if ((gamma == nullptr) != (beta == nullptr)) return std::nullopt;
  const auto cl = at::MemoryFormat::ChannelsLast;
  const at::Tensor cell = c ? c->contiguous(cl) : at::Tensor();
  const at::Tensor w = gamma ? gamma->contiguous() : at::Tensor(), b = beta ? beta->contiguous() : at::Tensor();
  auto h_out = at::empty({g.size(0), hidden, g.size(2), g.size(3)}, g.options().memory_format(cl));
  auto c_out = at::empty_like(h_out);
  LstmGatesArgs a;
  a.gates = g.data_ptr<float>();
  a.cell = cell.defined() ? cell.data_ptr<float>() : nullptr;
  a.gamma = gamma ? w.data_ptr<float>() : nullptr;
  a.beta = beta ? b.data_ptr<float>() : nullptr;
  a.eps = eps;
  a.hidden_out = h_out.data_ptr<float>();
  a.cell_out = c_out.data_ptr<float>();
  a.pixels = g.size(2) * g.size(3);
  a.hidden = hidden;
  at::parallel_for(0, g.size(0), 1, [&](int64_t begin, int64_t end) { LstmGatesAvx2(a, begin, end); });
  return std::make_pair(h_out, c_out);
#else
  (void)g, (void)c, (void)gamma, (void)beta, (void)eps, (void)hidden;
  return std::nullopt;
#endif
}

}  // namespace detail

ConvLstmCellImpl::ConvLstmCellImpl(const ConvLstmCellOptions& o) : options(o) {
  TORCH_CHECK(o.in_channels() > 0 && o.hidden_channels() > 0, "ConvLstmCell: channels must be > 0");
  TORCH_CHECK(o.kernel_size() % 2 == 1, "ConvLstmCell: kernel_size must be odd, got ", o.kernel_size());
  gates = register_module(
      "gates", torch::nn::Conv2d(torch::nn::Conv2dOptions(o.in_channels() + o.hidden_channels(), 4 * o.hidden_channels(),
                                                          o.kernel_size())
                                     .padding(o.kernel_size() / 2)));
  if (o.layer_norm()) norm = register_module("norm", torch::nn::GroupNorm(1, 4 * o.hidden_channels()));
}

LstmState ConvLstmCellImpl::forward(const torch::Tensor& x, const std::optional<LstmState>& state) {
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
  if (!options.layer_norm() || affine)
    if (auto fused = detail::FusedLstmGates(g, state ? &c : nullptr, affine ? &norm->weight : nullptr,
                                            affine ? &norm->bias : nullptr, affine ? norm->options.eps() : 0.0, hidden))
      return {fused->first, fused->second};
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
