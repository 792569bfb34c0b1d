#include "flow_step.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include <algorithm>
#include <atomic>

#include "flow_step_kernel.h"
#include "vmpc/core/error.h"

namespace vmpc::predictor::detail {

bool FusedFlowStepAvailable() {
#ifdef VMPC_FUSED_FLOW_STEP
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
#else
  return false;
#endif
}

int KernelThreads() {
  std::atomic<std::uint64_t> seen{0};
  at::parallel_for(0, 64, 1, [&](int64_t, int64_t) { seen |= std::uint64_t{1} << std::min(at::get_thread_num(), 63); });
  return __builtin_popcountll(seen.load());
}

bool FusedFlowStepApplies(const at::Tensor& heads, const at::Tensor& first, const at::Tensor& cur,
                          const at::Tensor& prev, int64_t num_masks, int64_t num_flows, const at::Tensor& residual) {
  if (!FusedFlowStepAvailable()) return false;
  for (const auto* t : {&heads, &first, &cur, &prev})
    if (!t->defined() || !t->device().is_cpu() || t->scalar_type() != at::kFloat || t->dim() != 4)
      return false;
  const int64_t N = first.size(0), C = first.size(1), H = first.size(2), W = first.size(3);
  if (residual.defined() && (!residual.device().is_cpu() || residual.scalar_type() != at::kFloat ||
                             residual.sizes() != at::IntArrayRef({N, heads.size(1), H, W})))
    return false;
  return cur.sizes() == first.sizes() && prev.sizes() == first.sizes() && heads.size(0) == N &&
         heads.size(1) == num_masks + 4 * num_flows && heads.size(2) * 2 == H && heads.size(3) * 2 == W && W % 8 == 0 &&
         num_masks == 2 * num_flows + 2 && num_masks <= kMaxFlowStepMasks && C <= kMaxFlowStepChannels;
}

#ifdef VMPC_FUSED_FLOW_STEP
namespace {

FlowStepArgs Args(const at::Tensor& heads, const at::Tensor& first, const at::Tensor& cur, const at::Tensor& prev,
                  int64_t num_masks, int64_t num_flows) {
  FlowStepArgs a;
  a.heads = heads.data_ptr<float>();
  a.first = first.data_ptr<float>();
  a.cur = cur.data_ptr<float>();
  a.prev = prev.data_ptr<float>();
  a.channels = first.size(1);
  a.height = first.size(2);
  a.width = first.size(3);
  a.half_height = heads.size(2);
  a.half_width = heads.size(3);
  a.num_masks = num_masks;
  a.num_flows = num_flows;
  return a;
}

// contiguous inputs (residual: undefined or contiguous)
at::Tensor Forward(const at::Tensor& heads, const at::Tensor& first, const at::Tensor& cur, const at::Tensor& prev,
                   int64_t num_masks, int64_t num_flows, const at::Tensor& residual) {
  auto out = at::empty(first.sizes(), first.options());
  FlowStepArgs a = Args(heads, first, cur, prev, num_masks, num_flows);
  a.out = out.data_ptr<float>();
  a.residual = residual.defined() ? residual.data_ptr<float>() : nullptr;
  at::parallel_for(0, first.size(0), 1, [&](int64_t begin, int64_t end) { FlowStepAvx2(a, begin, end); });
  return out;
}

// the step as an autograd node: the forward kernel, and the backward kernel
// from the saved inputs (the masks and samples are recomputed, not stored)
struct FlowStepFunction : torch::autograd::Function<FlowStepFunction> {
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& heads, const at::Tensor& first,
                            const at::Tensor& cur, const at::Tensor& prev, int64_t num_masks, int64_t num_flows,
                            const at::Tensor& residual) {
    const auto h = heads.contiguous(), f = first.contiguous(), c = cur.contiguous(), p = prev.contiguous();
    // no residual: an empty tensor (an autograd node's inputs are all defined); its
    // gradient is needs_input_grad(4): the index counts the tensor inputs only
    const auto r = residual.numel() > 0 ? residual.contiguous() : residual;
    ctx->save_for_backward({h, f, c, p, r});
    ctx->saved_data["masks"] = num_masks;
    ctx->saved_data["flows"] = num_flows;
    return Forward(h, f, c, p, num_masks, num_flows, r.numel() > 0 ? r : at::Tensor());
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const at::Tensor &heads = saved[0], &first = saved[1], &cur = saved[2], &prev = saved[3], &residual = saved[4];
    const auto grad = grads[0].contiguous();
    auto g_heads = at::empty_like(heads), g_cur = at::empty_like(cur), g_prev = at::empty_like(prev);
    at::Tensor g_first = ctx->needs_input_grad(1) ? at::empty_like(first) : at::Tensor();
    at::Tensor g_residual = residual.numel() > 0 ? at::empty_like(residual) : at::Tensor();
    FlowStepArgs a = Args(heads, first, cur, prev, ctx->saved_data["masks"].toInt(), ctx->saved_data["flows"].toInt());
    a.residual = g_residual.defined() ? residual.data_ptr<float>() : nullptr;
    FlowStepGrads g;
    g.out = grad.data_ptr<float>();
    g.heads = g_heads.data_ptr<float>();
    g.first = g_first.defined() ? g_first.data_ptr<float>() : nullptr;
    g.cur = g_cur.data_ptr<float>();
    g.prev = g_prev.data_ptr<float>();
    g.residual = g_residual.defined() ? g_residual.data_ptr<float>() : nullptr;
    at::parallel_for(0, first.size(0), 1,
                     [&](int64_t begin, int64_t end) { FlowStepBackwardAvx2(a, g, begin, end); });
    return {g_heads, g_first, ctx->needs_input_grad(2) ? g_cur : at::Tensor(),
            ctx->needs_input_grad(3) ? g_prev : at::Tensor(), at::Tensor(), at::Tensor(),
            ctx->needs_input_grad(4) ? g_residual : at::Tensor()};
  }
};

}  // namespace
#endif

at::Tensor FusedFlowStep(const at::Tensor& heads, const at::Tensor& first, const at::Tensor& cur,
                         const at::Tensor& prev, int64_t num_masks, int64_t num_flows, const at::Tensor& residual) {
  VMPC_CHECK(FusedFlowStepApplies(heads, first, cur, prev, num_masks, num_flows, residual),
             "FusedFlowStep: not applicable to heads ", heads.sizes(), " and frames ", first.sizes(),
             " (ask FusedFlowStepApplies first)");
#ifdef VMPC_FUSED_FLOW_STEP
  const bool grad = at::GradMode::is_enabled() &&
                    (heads.requires_grad() || first.requires_grad() || cur.requires_grad() || prev.requires_grad() ||
                     (residual.defined() && residual.requires_grad()));
  if (grad)
    return FlowStepFunction::apply(heads, first, cur, prev, num_masks, num_flows,
                                   residual.defined() ? residual : at::empty({0}, heads.options()));
  return Forward(heads.contiguous(), first.contiguous(), cur.contiguous(), prev.contiguous(), num_masks, num_flows,
                 residual.defined() ? residual.contiguous() : at::Tensor());
#else
  return {};
#endif
}

}  // namespace vmpc::predictor::detail
