#include "vmpc/predictor/video_discriminator.h"

#include <torch/torch.h>

namespace vmpc::predictor {

VideoDiscriminatorImpl::VideoDiscriminatorImpl(const VideoDiscriminatorOptions& o) : options(o) {
  TORCH_CHECK(!o.widths().empty(), "VideoDiscriminator: widths needs at least one entry");
  convs = register_module("convs", torch::nn::ModuleList());
  int64_t in = 3;
  for (int64_t w : o.widths()) {
    convs->push_back(torch::nn::Conv3d(torch::nn::Conv3dOptions(in, w, {3, 4, 4}).stride({1, 2, 2}).padding({1, 1, 1})));
    in = w;
  }
  head = register_module("head", torch::nn::Conv3d(torch::nn::Conv3dOptions(in, 1, 3).padding(1)));
}

torch::Tensor VideoDiscriminatorImpl::forward(const torch::Tensor& clips) {
  TORCH_CHECK(clips.dim() == 5 && clips.size(2) == 3, "VideoDiscriminator: clips must be [N, T, 3, H, W], got ",
              clips.sizes());
  torch::Tensor h = clips.permute({0, 2, 1, 3, 4}) * 2 - 1;  // [N, 3, T, H, W] in [-1, 1]
  for (const auto& m : *convs) h = torch::leaky_relu(m->as<torch::nn::Conv3d>()->forward(h), 0.2);
  return head(h).mean({1, 2, 3, 4});
}

torch::Tensor LsganDiscriminatorLoss(const torch::Tensor& real, const torch::Tensor& fake) {
  return 0.5 * (real - 1).pow(2).mean() + 0.5 * fake.pow(2).mean();
}

torch::Tensor LsganGeneratorLoss(const torch::Tensor& fake) { return 0.5 * (fake - 1).pow(2).mean(); }

}  // namespace vmpc::predictor
