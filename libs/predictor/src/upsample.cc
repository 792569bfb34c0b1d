#include "upsample.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include "flow_step.h"
#include "upsample_kernel.h"

namespace vmpc::predictor::detail {
#ifdef VMPC_FUSED_FLOW_STEP
namespace {

at::Tensor Forward(const at::Tensor& x) {
  const int64_t h = x.size(2), w = x.size(3);
  const at::Tensor in = x.contiguous();
  auto out = at::empty({x.size(0), x.size(1), 2 * h, 2 * w}, x.options());
  const float* src = in.data_ptr<float>();
  float* dst = out.data_ptr<float>();
  at::parallel_for(0, x.size(0) * x.size(1), 1,
                   [&](int64_t begin, int64_t end) { Upsample2xAvx2(src, dst, h, w, begin, end); });
  return out;
}

at::Tensor Backward(const at::Tensor& grad, int64_t h, int64_t w) {
  const at::Tensor g = grad.contiguous();
  auto out = at::empty({grad.size(0), grad.size(1), h, w}, grad.options());
  const float* src = g.data_ptr<float>();
  float* dst = out.data_ptr<float>();
  at::parallel_for(0, grad.size(0) * grad.size(1), 1,
                   [&](int64_t begin, int64_t end) { Upsample2xBackwardAvx2(src, dst, h, w, begin, end); });
  return out;
}

struct Upsample2xFunction : public torch::autograd::Function<Upsample2xFunction> {
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& x) {
    ctx->saved_data["h"] = x.size(2);
    ctx->saved_data["w"] = x.size(3);
    return Forward(x);
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    return {Backward(grads[0], ctx->saved_data["h"].toInt(), ctx->saved_data["w"].toInt())};
  }
};

}  // namespace

bool Upsample2xApplies(const at::Tensor& x) {
  // a channel slice of a plain tensor counts (copied once); a channels-last one
  // goes to ATen's own channels-last kernel, which is fast
  return FusedFlowStepAvailable() && x.defined() && x.device().is_cpu() && x.scalar_type() == at::kFloat &&
         x.dim() == 4 && x.suggest_memory_format() == at::MemoryFormat::Contiguous && x.size(1) >= 2 && x.size(2) >= 2 &&
         x.size(3) % 8 == 0;  // the widths where ATen's kernel rounds as this one (its vector loop)
}

at::Tensor Upsample2x(const at::Tensor& x) {
  if (x.requires_grad() && at::GradMode::is_enabled()) return Upsample2xFunction::apply(x);
  return Forward(x);
}
#else
bool Upsample2xApplies(const at::Tensor&) { return false; }
at::Tensor Upsample2x(const at::Tensor&) { TORCH_CHECK(false, "Upsample2x: built without the AVX2 kernels"); }
#endif

}  // namespace vmpc::predictor::detail
