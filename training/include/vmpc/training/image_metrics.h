#pragma once
/// Image quality for validation: PSNR and SSIM (Wang et al. 2004; 11×11
/// Gaussian window, σ = 1.5) of images in [0, 1], per image.
#include <ATen/core/Tensor.h>

namespace vmpc::training {

/// a, b [N, C, H, W] -> [N]
at::Tensor Psnr(const at::Tensor& a, const at::Tensor& b);
/// a, b [N, C, H, W] (H, W >= 11) -> [N]
at::Tensor Ssim(const at::Tensor& a, const at::Tensor& b);

}  // namespace vmpc::training
