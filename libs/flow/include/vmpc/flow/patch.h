#pragma once
/// The patch statistics with which a designated pixel is found again from a
/// registration flow (docs/design.md section 6): the planner's estimator and the
/// registration trainer's validation use the same ones.
#include <ATen/core/Tensor.h>

#include <array>

namespace vmpc::flow {

/// 5×5 at heights under 96 px, 11×11 from 96 px (docs/design.md section 6).
int PatchSize(int image_height);
/// The median of each flow channel over a size×size patch centred at the
/// pixel nearest `p` = (x, y) (clipped to the image): flow [2, H, W] -> (x, y);
/// with an even count the mean of the middle two.
std::array<double, 2> PatchMedian(const at::Tensor& flow, const std::array<double, 2>& p, int size);
/// The mean absolute difference of two [C, H, W] images over the same patch.
double PatchError(const at::Tensor& a, const at::Tensor& b, const std::array<double, 2>& p, int size);

}  // namespace vmpc::flow
