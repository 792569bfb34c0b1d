#include "flow_step.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>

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

bool FusedFlowStepApplies(const at::Tensor& heads, const at::Tensor& first, const at::Tensor& cur,
                          const at::Tensor& prev, int64_t num_masks, int64_t num_flows) {
  if (!FusedFlowStepAvailable()) return false;
  for (const auto* t : {&heads, &first, &cur, &prev})
    if (!t->defined() || !t->device().is_cpu() || t->scalar_type() != at::kFloat || t->dim() != 4 || t->requires_grad())
      return false;
  const int64_t N = first.size(0), C = first.size(1), H = first.size(2), W = first.size(3);
  return cur.sizes() == first.sizes() && prev.sizes() == first.sizes() && heads.size(0) == N &&
         heads.size(1) == num_masks + 4 * num_flows && heads.size(2) * 2 == H && heads.size(3) * 2 == W && W % 8 == 0 &&
         num_masks == 2 * num_flows + 2 && num_masks <= kMaxFlowStepMasks && C <= kMaxFlowStepChannels;
}

at::Tensor FusedFlowStep(const at::Tensor& heads, const at::Tensor& first, const at::Tensor& cur,
                         const at::Tensor& prev, int64_t num_masks, int64_t num_flows) {
  VMPC_CHECK(FusedFlowStepApplies(heads, first, cur, prev, num_masks, num_flows),
             "FusedFlowStep: not applicable to heads ", heads.sizes(), " and frames ", first.sizes(),
             " (ask FusedFlowStepApplies first)");
#ifdef VMPC_FUSED_FLOW_STEP
  const auto h = heads.contiguous(), f = first.contiguous(), c = cur.contiguous(), p = prev.contiguous();
  auto out = at::empty(first.sizes(), first.options());
  FlowStepArgs a;
  a.heads = h.data_ptr<float>();
  a.first = f.data_ptr<float>();
  a.cur = c.data_ptr<float>();
  a.prev = p.data_ptr<float>();
  a.out = out.data_ptr<float>();
  a.channels = first.size(1);
  a.height = first.size(2);
  a.width = first.size(3);
  a.half_height = heads.size(2);
  a.half_width = heads.size(3);
  a.num_masks = num_masks;
  a.num_flows = num_flows;
  at::parallel_for(0, first.size(0), 1, [&](int64_t begin, int64_t end) { FlowStepAvx2(a, begin, end); });
  return out;
#else
  return {};
#endif
}

}  // namespace vmpc::predictor::detail
