#pragma once
/// The registration interface (docs/design.md section 8) and its convention (docs/design.md
/// section 5):  R(I_a, I_b) = F with  Î_b(p) = I_a(p + F(p))  (bilinear; see
/// vmpc/flow/warp.h), so a pixel d designated in I_b is found in I_a at
/// d + F(d).  The planner batches every (camera, start/goal) pair into one
/// call: M = 2V.
#include <ATen/core/Tensor.h>

namespace vmpc::registration {

class Registration {
 public:
  virtual ~Registration() = default;
  /// sources, targets [M, 3, H, W] in [0, 1] -> flows [M, 2, H, W], no autograd.
  virtual at::Tensor Register(const at::Tensor& sources, const at::Tensor& targets) = 0;
  virtual int image_height() const = 0;
  virtual int image_width() const = 0;
};

}  // namespace vmpc::registration
