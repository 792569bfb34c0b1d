#include "lstm_gates.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>

#include "flow_step.h"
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

}  // namespace vmpc::predictor
